"""Every branch of every goal operation of the engine is reached by the engine check of
`verify` and by the differential tests (issue 28: a one-line bug in the several-key
modification branch went unseen because nothing ever modified two keys at once).

Measured with coverage.py's branch coverage over ``gmodsctl/runtime/engine.py`` while
the harness below runs: `verify`'s engine check on models of every shape, under the
corrected reading and every visible seeded reading; the fast-path/generic differential
tests; the random-trace tests; and a table of refused operations. A branch that is not
reached fails the test, unless :data:`UNREACHABLE` names it with the reason."""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

coverage = pytest.importorskip("coverage")

from gmodsctl.runtime import engine as engine_module  # noqa: E402

if TYPE_CHECKING:
    from gmodsctl.runtime import Engine

ENGINE = Path(engine_module.__file__).resolve()

OPERATIONS = ("_new", "_blocked", "_activate", "_finish", "_verdict", "start", "event",
              "_event_triggers", "_event_values", "_plan_creation", "_plan_removals",
              "achieve", "fail", "_settle", "create", "remove", "modify",
              "_apply_modification", "_propagate_generic", "_propagate_corrected")
"""The goal operations (GoalEngine) and the helpers they are made of."""

UNREACHABLE: dict[tuple[str, str], str] = {
    ("_new", "if parent is not None and not parent.live:"):
        "every caller refuses or never picks a final parent: create refuses it, events "
        "create under an ancestor of an active source, and untriggered children are made "
        "under the instance just made",
    ("_plan_creation", "if parent is None:"):
        "the trigger-scope rule (check's trigger-scope, refused before run): the target's "
        "parent spec is an ancestor-or-self of the source's",
    ("_plan_removals", "if scope is None:"):
        "the common ancestor of source and target specs is an ancestor-or-self of the "
        "source spec, so every source instance has one",
    ("_new", "if inst.live:"):
        "a new instance is final only under a final parent (the first entry)",
    ("_blocked", "if scope is None:"):
        "the common ancestor of A and B in `A precedes B` is an ancestor-or-self of B's "
        "spec, so every B instance has one",
    ("_propagate_generic", "if mh and mv is not None:"):
        "reached only after a change, which a reading that records propagation in mod "
        "always records (mh true, mv the new value)",
    ("modify", "if was_enabled:"):
        "the test process runs with the garbage collector enabled (the other exit is for "
        "callers that disabled it)",
}


def refusals() -> None:
    """Operations the engine must refuse, one per refusal branch."""
    from gmodsctl.parse import parse_model
    from gmodsctl.runtime import Engine, Refused

    m = parse_model("""model refusals
goal Root(k in {"a", "b"}) and {
    goal Src(k)
    goal T(k, j) and { goal U(k, j) }
    goal V(k) and { goal W(k) }
}
trigger t(j) : Src -> T
trigger t(j) : Src -x T
trigger t(j) : Src -x U
trigger wipe : Src -x U
Src precedes V
""")
    cases: list[Callable[[Engine], object]] = [
        lambda e: e.start({"k": "a", "zz": "1"}),        # extra key
        lambda e: e.start({}),                           # missing key
        lambda e: e.start({"k": "c"}),                   # outside the domain
        lambda e: e.modify("Root[1]", {"k": "a"}),       # not started
    ]
    for case in cases:
        with pytest.raises(Refused):
            case(Engine(m))
    lenient = Engine(m, lenient=True)
    lenient.start({"k": "a", "zz": "1"})
    lenient.modify("Root[1]", {"zz": "2"})
    lenient.event("t", {"j": "x", "zz": "y"}, "Src[1]")
    lenient.create("T", {"j": "y", "zz": "q"}, "Root[1]")
    e = Engine(m)
    e.start({"k": "a"})
    started: list[Callable[[], object]] = [
        lambda: e.start({"k": "a"}),
        lambda: e.modify("Nope[1]", {"k": "a"}),
        lambda: e.modify("Root[1]", {"zz": "a"}),
        lambda: e.event("nope", {}, "Src[1]"),
        lambda: e.event("t", {}, "Src[1]"),
        lambda: e.event("t", {"j": "x", "zz": "y"}, "Src[1]"),
        lambda: e.event("t", {"j": "x"}, "V[1]"),
        lambda: e.create("Nope", {}, "Root[1]"),
        lambda: e.create("U", {}, "Root[1]"),
        lambda: e.create("T", {"zz": "1", "j": "x"}, "Root[1]"),
        lambda: e.create("T", {}, "Root[1]"),
        lambda: e.remove("Root[1]"),
    ]
    for op in started:
        with pytest.raises(Refused):
            op()
    assert e.instances["W[1]"].state.value == "triggered"   # under a waiting parent
    e.create("Src", {}, "Root[1]")          # a second source V waits for ...
    e.achieve("Src[2]")                     # ... ends: V and W are looked at, still wait
    assert e.instances["W[1]"].state.value == "triggered"
    e.event("t", {"j": "x"}, "Src[1]")      # creates T[2] (and its U) ...
    e.event("t", {"j": "x"}, "Src[1]")      # ... which this removes, U with it (obviated
    assert e.instances["U[1]"].state.value == "removed"    # before its own removal)
    e.event("t", {"j": "y"}, "Src[1]")
    e.event("wipe", {}, "Src[1]")           # a negative trigger without keys: every U
    assert e.instances["U[3]"].state.value == "removed"
    e.achieve("Src[1]")
    for op in (lambda: e.modify("Src[1]", {"k": "b"}), lambda: e.remove("Src[1]"),
               lambda: e.achieve("Src[1]"), lambda: e.event("t", {"j": "x"}, "Src[1]")):
        with pytest.raises(Refused):
            op()
    e.achieve("W[1]")                        # V is achieved with it (AND)
    assert e.instances["V[1]"].state.value == "achieved"
    with pytest.raises(Refused):
        e.create("W", {}, "V[1]")


def shipped_traces() -> None:
    """Every shipped example trace on the fast path and on the generic rules: the same
    final instance model (a differential over the scenarios users run)."""
    from gmodsctl.parse import parse_model_file
    from gmodsctl.runtime.engine import GoalEngine
    from gmodsctl.semantics.readings import semantics
    from gmodsctl.trace import ops as T
    from gmodsctl.trace.parse import parse_trace
    from gmodsctl.trace.run import run_trace
    from tests.conftest import ROOT

    for path in sorted((ROOT / "examples").rglob("*.trace")):
        trace = parse_trace(path.read_text(encoding="utf-8"), str(path))
        model_path = next((path.parent / op.path for op in trace.ops
                           if isinstance(op, T.ModelRef)), None)
        if model_path is None or not model_path.is_file():
            continue
        model = parse_model_file(model_path)
        sem = next((semantics(op.name) for op in trace.ops
                    if isinstance(op, T.SemanticsOp)), semantics("corrected"))
        snaps = []
        for fast in (True, False):
            GoalEngine.fast_path = fast
            try:
                rep = run_trace(trace, model, sem, keep_going=True)
            finally:
                GoalEngine.fast_path = True
            snaps.append(rep.engine.snapshot())
        assert snaps[0] == snaps[1], path


def harness() -> None:
    from gmodsctl.parse import parse_model_file
    from gmodsctl.semantics.readings import CORRECTED, MUTANTS, READINGS
    from tests.conftest import ROOT
    from tests.runtime import test_differential as D
    from tests.runtime import test_properties as TP
    from tests.verifier.test_engine_mutants import BRANCH, CHAIN, TEAM
    from verifier.bmc import Bmc
    from verifier.run import Options, verify_model
    from verifier.z3api import Prover

    fig = parse_model_file(ROOT / "examples/errata/fig525.gmods")
    for m in (TEAM, CHAIN, BRANCH, TP.MODEL, D.SHAPES, fig):
        verify_model(m, "<m>", CORRECTED, Options(czm=False))
    for sem in [*READINGS.values(), *MUTANTS.values()]:
        if sem is not CORRECTED:
            Bmc(fig, sem, Prover(), depth=3, instances=2, whole_modifies=True).run()
    for name in ("test_fast_path_equals_generic_rules",
                 "test_fast_path_equals_generic_rules_on_deep_trees",
                 "test_fast_path_equals_generic_rules_on_other_shapes"):
        getattr(D, name)()
    TP.test_random_traces()
    shipped_traces()
    refusals()


def measure() -> list[tuple[str, str, str]]:
    """Runs the harness under branch coverage (in a process of its own: hypothesis and
    pytest would otherwise share the trace hook with coverage)."""
    cov = coverage.Coverage(branch=True, data_file=None, include=[str(ENGINE)])
    cov.start()
    try:
        harness()
    finally:
        cov.stop()
    analysis = cov._analyze(str(ENGINE))
    missing = analysis.missing_branch_arcs()
    src = ENGINE.read_text(encoding="utf-8").splitlines()
    spans: list[tuple[str, int, int]] = []
    for node in ast.walk(ast.parse("\n".join(src))):
        if isinstance(node, ast.FunctionDef) and node.name in OPERATIONS:
            spans.append((node.name, node.lineno, node.end_lineno or node.lineno))
    out = []
    for line, exits in sorted(missing.items()):
        fn = next((n for n, a, b in spans if a <= line <= b), None)
        if fn is None:
            continue
        for x in exits:
            dest = src[x - 1].strip() if x > 0 else "(leaves the function)"
            out.append((fn, src[line - 1].strip(), dest))
    return out


def branches_not_reached() -> list[tuple[str, str, str]]:
    import json
    import os
    import subprocess
    import sys

    from tests.conftest import ROOT

    code = ("import json, sys; import tests.conftest; "
            "from tests.runtime.test_branch_coverage import measure; "
            "json.dump(measure(), sys.stdout)")
    got = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=600,
                         env={**os.environ, "PYTHONHASHSEED": "0", "CI": "true"})
    assert got.returncode == 0, got.stderr[-3000:]
    return [(a, b, c) for a, b, c in json.loads(got.stdout)]


def test_every_branch_of_every_operation_is_reached() -> None:
    missing = branches_not_reached()
    unexplained = [m for m in missing if (m[0], m[1]) not in UNREACHABLE]
    assert not unexplained, "branches no engine check or differential test reaches:\n" + \
        "\n".join(f"{fn}: `{line}` -> `{dest}`" for fn, line, dest in unexplained)


def test_the_unreachable_table_names_real_branches() -> None:
    src = ENGINE.read_text(encoding="utf-8")
    for (_, line), why in UNREACHABLE.items():
        assert line in src and why
