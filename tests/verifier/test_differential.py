"""Differential: on random C5.1-valid models and random traces, models the induction
proves never show a violation in the interpreter's runtime checker; and under a seeded
bug, every bounded counterexample shows one when replayed."""

from __future__ import annotations

from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.check.lint import lint_text
from gmodsctl.model import Model
from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine, Refused
from gmodsctl.runtime.constraints import check_instances
from gmodsctl.semantics.readings import CORRECTED, semantics
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import run_trace
from tests.runtime.test_properties import OPS, apply_random
from verifier.bmc import Bmc
from verifier.induction import Induction
from verifier.z3api import Prover, Verdict

KEYS = ["k1", "k2", "k3"]


@st.composite
def valid_models(draw: st.DrawFn) -> Model:
    """A goal tree where untriggered goals take a subset of their parent's keys and
    triggered ones exactly the parent's keys plus their trigger's."""
    n = draw(st.integers(2, 7))
    parents = [None] + [draw(st.integers(0, i - 1)) for i in range(1, n)]
    keys: list[list[str]] = []
    triggered: list[tuple[int, list[str]] | None] = []
    lines = []
    for i in range(n):
        p = parents[i]
        pk = keys[p] if p is not None else []
        if p is not None and i > 1 and draw(st.booleans()):
            extra = draw(st.lists(st.sampled_from(KEYS), unique=True, max_size=2))
            src = draw(st.sampled_from([j for j in range(i) if _under(j, p, parents)]))
            keys.append(sorted(set(pk) | set(extra)))
            triggered.append((src, extra))
        else:
            own = draw(st.lists(st.sampled_from(KEYS), unique=True, max_size=3)) \
                if p is None else draw(st.lists(st.sampled_from(pk), unique=True)) if pk else []
            keys.append(sorted(own))
            triggered.append(None)
    def goal(i: int, indent: str) -> None:
        kids = [j for j in range(n) if parents[j] == i]
        params = f"({', '.join(keys[i])})" if keys[i] else ""
        if kids:
            lines.append(f"{indent}goal G{i}{params} and {{")
            for j in kids:
                goal(j, indent + "    ")
            lines.append(f"{indent}}}")
        else:
            lines.append(f"{indent}goal G{i}{params}")
    goal(0, "")
    for i, t in enumerate(triggered):
        if t is not None:
            src, extra = t
            ks = f"({', '.join(extra)})" if extra else ""
            lines.append(f"trigger e{i}{ks} : G{src} -> G{i}")
    text = "model rnd\n" + "\n".join(lines) + "\n"
    result = lint_text(text)
    assert not [d for d in result.diagnostics if d.code in ("C5.1", "trigger-scope")], \
        (text, result.diagnostics)
    return parse_model(text)


def _under(j: int, p: int, parents: list[int | None]) -> bool:
    node: int | None = j
    while node is not None:
        if node == p:
            return True
        node = parents[node]
    return False


@settings(max_examples=40)
@given(valid_models(), OPS)
def test_proved_models_never_violate_at_run_time(m: Model, ops: list[Any]) -> None:
    rep = Induction(m, CORRECTED, Prover()).run()
    assert all(o.verdict is Verdict.PROVED for o in rep.obligations)
    e = Engine(m)
    root = m.root
    assert root is not None
    e.start({k: "a" for k in root.keys})
    for op in ops:
        try:
            apply_random(e, op)
        except Refused:
            pass
        assert check_instances(m, e.instances.values()) == []


@settings(max_examples=15)
@given(valid_models(), st.sampled_from(["no-propagation", "children-only", "flat",
                                        "overwrite-trigger-keys", "no-mod-record"]))
def test_every_bounded_counterexample_replays(m: Model, bug: str) -> None:
    sem = semantics(bug)
    rep = Bmc(m, sem, Prover(), depth=3, instances=1, budget_s=30).run()
    cx = rep.counterexample
    if cx is None:
        # no counterexample is a result only when the search finished its bound
        assert not rep.timed_out and rep.complete_depth == 3
        return
    report = run_trace(parse_trace(cx.trace_text("m.gmods", 3), "cx.trace"), m, sem)
    found = report.first_violation
    assert found is not None
    assert (found[1].constraint, found[1].instance, found[1].key) == \
        (cx.constraint, cx.instance, cx.key)
