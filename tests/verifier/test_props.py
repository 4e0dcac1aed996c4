"""Properties (docs/properties.md): every verdict the checker can give, on models where
the answer is known by hand; traces that replay under `run`; the robust check against a
brute force over agent subsets; and seeded bugs in the evaluator and the search, each of
which makes one of these tests fail."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.check.checkers import check_model
from gmodsctl.cli import cli
from gmodsctl.model import Model
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.runtime import props as RP
from gmodsctl.semantics.readings import CORRECTED
from gmodsctl.trace import ops as T
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import run_trace
from tests.conftest import ROOT
from verifier import props as VP
from verifier.props import PropVerdict, check_property

SMALL = """model small
goal R and {
    goal A
    goal B(k)
}
trigger go(k) : A -> B
A precedes B
"""

CLOSED = """model closed
goal R and {
    goal A
    goal B
}
A precedes B
"""

IED = parse_model_file(ROOT / "specs/ied.gmods")
RECON = parse_model_file(ROOT / "specs/recon.gmods")


def with_props(text: str, *props: str) -> Model:
    m = parse_model(text + "\n".join(props) + "\n")
    errors = [d for d in check_model(m) if d.severity.value == "error"]
    assert errors == [], errors
    return m


def check(m: Model, name: str, depth: int = 6) -> VP.PropResult:
    p = next(p for p in m.properties if p.name == name)
    r = check_property(m, CORRECTED, p, depth)
    VP.confirm(m, CORRECTED, r)
    return r


def replay(m: Model, ops: list[T.Op]) -> list[tuple[int, bool]]:
    report = run_trace(T.Trace("<t>", tuple(ops)), m, CORRECTED, keep_going=True)
    return [(s.step, s.ok) for s in report.steps]


# ---- verdicts ---------------------------------------------------------------------------------
def test_proved_when_the_state_space_closes() -> None:
    m = with_props(CLOSED, "property RootWhileA : always forall a in A: a is active => R is active")
    r = check(m, "RootWhileA")
    assert r.verdict is PropVerdict.PROVED and r.complete_depth < 6 and r.exit_code == 0


def test_bounded_is_never_called_proved() -> None:
    prop = next(p for p in IED.properties if p.name == "PatrolInArea")
    r = VP.PropertySearch(IED, CORRECTED, prop, windows=False).run()
    assert r.verdict is PropVerdict.BOUNDED and r.complete_depth == 6
    assert "not a proof" in r.summary()
    # the window proof (verifier/stateproof.py) turns the same search into a proof
    proved = check(IED, "PatrolInArea")
    assert proved.verdict is PropVerdict.PROVED and "state windows" in proved.summary()


def test_shortest_counterexample_replays_to_the_violating_step() -> None:
    r = check(IED, "NoSharedSector")
    assert r.verdict is PropVerdict.VIOLATED and r.operations == 5
    assert r.ops is not None
    steps = replay(IED, r.ops)
    assert steps[-1] == (len(r.ops), False) and all(ok for _, ok in steps[:-1])
    # shortest: nothing at depth 4 violates (two patrols need start, monitor, 2 x patrol,
    # and the achievement of DivideArea that activates them)
    shallow = check_property(IED, CORRECTED, r.prop, depth=4)
    assert shallow.verdict is not PropVerdict.VIOLATED


def test_witness_replays_and_holds() -> None:
    r = check(IED, "DefuseReachable")
    assert r.verdict is PropVerdict.WITNESSED and r.ops is not None
    assert all(ok for _, ok in replay(IED, r.ops))


def test_impossible_when_no_reachable_state_satisfies_it() -> None:
    m = with_props(SMALL, "property RootRemoved : possible R is removed")
    r = check(m, "RootRemoved", depth=8)
    # triggers repeat (go from A), so the space is open: not found, never impossible
    assert r.verdict is PropVerdict.NOT_FOUND and r.exit_code == 3
    closed = with_props(CLOSED, "property RootRemoved : possible R is removed")
    r2 = check(closed, "RootRemoved")
    assert r2.verdict is PropVerdict.IMPOSSIBLE and r2.exit_code == 1


def test_not_found_within_the_bound() -> None:
    m = with_props(SMALL, "property ThreeB : possible count(B is active) >= 3")
    assert check(m, "ThreeB", depth=4).verdict is PropVerdict.NOT_FOUND
    assert check(m, "ThreeB", depth=6).verdict is PropVerdict.WITNESSED


def test_vacuous_antecedent_is_reported() -> None:
    m = with_props(SMALL, "property Vac : always forall b in B: b is removed => R is active")
    prop = next(p for p in m.properties if p.name == "Vac")
    r = VP.PropertySearch(m, CORRECTED, prop, windows=False).run()
    assert r.verdict is PropVerdict.VACUOUS and r.exit_code == 3
    assert any("b is removed" in n for n in r.notes)
    # the window proof shows it holds for any trace (B is never removed): proved, and the
    # note keeps the vacuity
    proved = check(m, "Vac")
    assert proved.verdict is PropVerdict.PROVED
    assert any("never held: b is removed" in n for n in proved.notes)


def test_robust_names_the_smallest_breaking_set() -> None:
    m = with_props(IED_TEXT, "property Two : robust against loss of 2 agents")
    res = check(m, "Two")
    assert res.verdict is PropVerdict.VIOLATED and res.breaking == ["defuser1"]
    assert res.ops is not None and replay(m, res.ops)[-1][1] is False


IED_TEXT = (ROOT / "specs/ied.gmods").read_text(encoding="utf-8")


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.sampled_from(["c1", "c2", "c3"]), max_size=3), min_size=1,
                max_size=6), st.integers(0, 3))
def test_robust_matches_brute_force(agents: list[list[str]], n: int) -> None:
    """The exact answer against every subset of n agents."""
    lines = ["model rob", "goal R and { goal X goal Y }", "capability c1, c2, c3",
             "role RX { achieves X requires c1 }", "role RY { achieves Y requires c2, c3 }",
             "role RY2 { achieves Y requires c1, c3 }"]
    for i, caps in enumerate(agents):
        body = ", ".join(f"{c} = 1" for c in sorted(set(caps)))
        lines.append(f"agent a{i}" + (f" {{ possesses {body} }}" if body else ""))
    lines.append(f"property P : robust against loss of {n} agents")
    m = parse_model("\n".join(lines) + "\n")
    res = VP.robust(m, m.properties[0])
    pool = [(a.name, m.agent_possesses(a), m.agent_has(a)) for a in m.agents]
    broken = any(RP.uncovered(m, [(p, h) for name, p, h in pool if name not in lost])
                 for k in range(min(n, len(pool)) + 1)
                 for lost in itertools.combinations([x[0] for x in pool], k))
    assert (res.verdict is PropVerdict.VIOLATED) == broken
    if broken:
        assert res.breaking is not None and len(res.breaking) <= n
        rest = [(p, h) for name, p, h in pool if name not in res.breaking]
        assert RP.uncovered(m, rest)
        smaller = any(RP.uncovered(m, [(p, h) for name, p, h in pool if name not in lost])
                      for lost in itertools.combinations([x[0] for x in pool],
                                                         len(res.breaking) - 1)) \
            if res.breaking else False
        assert not smaller


def test_every_shipped_property_meets_its_expectation() -> None:
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model_file(path)
        assert m.properties, path
        outcomes = [check(m, p.name) for p in m.properties]
        assert [r.exit_code for r in outcomes] == [0] * len(outcomes), path
        assert any(p.expected == "violated" for p in m.properties), path


# ---- seeded bugs: each makes a test above fail --------------------------------------------------
def test_mutant_quantifier_skips_the_last_instance(monkeypatch: pytest.MonkeyPatch) -> None:
    real = RP.domain
    monkeypatch.setattr(RP, "domain", lambda e, name: real(e, name)[:-1])
    r = check(IED, "NoSharedSector")
    assert not (r.verdict is PropVerdict.VIOLATED and r.operations == 5)


def test_mutant_never_read_as_always(monkeypatch: pytest.MonkeyPatch) -> None:
    m = with_props(SMALL, "property NoRemoval : never R is removed")
    assert check(m, "NoRemoval").verdict is PropVerdict.PROVED     # the root is never removed
    real = RP.state_holds

    def as_always(prop: object, engine: object, vacuity: object = None) -> bool:
        p = prop
        if p.kind == "never":  # type: ignore[attr-defined]
            assert p.body is not None  # type: ignore[attr-defined]
            return RP.Evaluator(engine, vacuity).holds(p.body)  # type: ignore[arg-type,attr-defined]
        return real(prop, engine, vacuity)  # type: ignore[arg-type]

    monkeypatch.setattr(VP, "state_holds", as_always)
    assert check(m, "NoRemoval").verdict in (PropVerdict.VIOLATED, PropVerdict.UNKNOWN)


MODIFIED = with_props("""model modified
goal Root(k in {"x"}) and {
    goal A(k)
}
""", 'property NoY : never exists a in A: a.k == "y"')
"""Only a modification can give A's k the value "y": start takes "x" (the domain)."""


def test_mutant_search_skips_modify(monkeypatch: pytest.MonkeyPatch) -> None:
    r = check(MODIFIED, "NoY")
    assert r.verdict is PropVerdict.VIOLATED
    real = VP.PropertySearch.menu

    def no_modify(self: VP.PropertySearch, e: object) -> object:
        return (op for op in real(self, e) if not isinstance(op, T.Modify))  # type: ignore[arg-type]

    monkeypatch.setattr(VP.PropertySearch, "menu", no_modify)
    assert check(MODIFIED, "NoY").verdict is not PropVerdict.VIOLATED


def test_a_value_copied_into_a_domain_is_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    """A's level has a domain, Root's has none: a modification of Root's level outside it
    is refused where Eq. 5.7 would copy it (issue 26), so Known holds - and an engine that
    skips that check (a seeded bug) lets the search violate it. (Recon's LevelsKnown was
    this finding before values were checked where they are copied.)"""
    from gmodsctl.runtime.engine import Engine

    m = with_props("""model levels
goal Root(level) and {
    goal A(level in {"LOW", "HIGH"})
}
""", 'property Known : always forall a in A: a.level == "LOW" or a.level == "HIGH"')
    assert check(m, "Known").verdict in (PropVerdict.PROVED, PropVerdict.BOUNDED)
    monkeypatch.setattr(Engine, "_check_propagated", lambda self, res, undo: None)
    assert check(m, "Known").verdict is PropVerdict.VIOLATED


def test_mutant_blind_to_an_observed_key(monkeypatch: pytest.MonkeyPatch) -> None:
    """The key reduction is what makes the search fast; observing too few keys is a bug
    that test_observed_keys_reaches_distinct_values catches."""
    monkeypatch.setattr(VP, "observed_keys", lambda m, p: frozenset())
    m = with_props(SMALL, "property Same : possible exists a, b in B: a != b and "
                   "a.k != b.k and a is active and b is active")
    assert check(m, "Same").verdict is PropVerdict.NOT_FOUND


def test_observed_keys_reaches_distinct_values() -> None:
    m = with_props(SMALL, "property Same : possible exists a, b in B: a != b and "
                   "a.k != b.k and a is active and b is active")
    r = check(m, "Same")
    assert r.verdict is PropVerdict.WITNESSED and r.ops is not None


# ---- the CLI ------------------------------------------------------------------------------------
def test_cli_property_selection_and_traces(tmp_path: Path) -> None:
    spec = ROOT / "specs/ied.gmods"
    cx = tmp_path / "cx.trace"
    res = CliRunner().invoke(cli, ["verify", str(spec), "--property", "PatrolInArea"])
    assert res.exit_code == 0 and "PROVED    property PatrolInArea" in res.output and \
        "C5.3" not in res.output
    bad = tmp_path / "bad.gmods"
    bad.write_text(IED_TEXT.replace('@expect("violated")\n', ""), encoding="utf-8")
    res = CliRunner().invoke(cli, ["verify", str(bad), "--property", "NoSharedSector",
                                   "--counterexample", str(cx)])
    assert res.exit_code == 1, res.output
    run = CliRunner().invoke(cli, ["run", str(cx)])
    assert run.exit_code == 1 and "expect property NoSharedSector   FAILED" in run.output
    res = CliRunner().invoke(cli, ["verify", str(spec), "--property", "NoSuch"])
    assert res.exit_code == 2 and "no property NoSuch" in res.output
    out = tmp_path / "w"
    res = CliRunner().invoke(cli, ["verify", str(spec), "--property", "DefuseReachable",
                                   "--witness-dir", str(out), "--format", "json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    prop = doc["files"][0]["properties"][0]
    assert prop["verdict"] == "possible"
    assert prop["trace_path"] == str(out / "DefuseReachable.trace")
    assert CliRunner().invoke(cli, ["run", prop["trace_path"]]).exit_code == 0


def test_trace_parse_of_expect_property() -> None:
    t = parse_trace('model "x.gmods"\nstart\nexpect property P\n', "t.trace")
    assert t.ops[-1] == T.Expect("property", "P")


def test_failing_expect_names_the_binding() -> None:
    r = check(IED, "NoSharedSector")
    assert r.replay is not None and "a = PatrolArea[1], b = PatrolArea[2]" in r.replay


def test_sarif_and_github_locate_the_property(tmp_path: Path) -> None:
    bad = tmp_path / "bad.gmods"
    bad.write_text(IED_TEXT.replace('@expect("violated")\n', ""), encoding="utf-8")
    line = next(i for i, text in enumerate(bad.read_text().splitlines(), start=1)
                if text.startswith("property NoSharedSector"))
    res = CliRunner().invoke(cli, ["verify", str(bad), "--property", "NoSharedSector",
                                   "--property", "PatrolInArea", "--format", "sarif"])
    assert res.exit_code == 1, res.output
    results = json.loads(res.output)["runs"][0]["results"]
    assert [r["ruleId"] for r in results] == ["property/NoSharedSector"]
    assert results[0]["locations"][0]["physicalLocation"]["region"]["startLine"] == line
    res = CliRunner().invoke(cli, ["verify", str(bad), "--property", "NoSharedSector",
                                   "--format", "github"])
    assert res.output.startswith(f"::error file={bad},line={line},")


def test_allocate_without_the_breaking_set() -> None:
    spec = str(ROOT / "specs/emergency.gmods")
    res = CliRunner().invoke(cli, ["verify", spec, "--property", "OneAgentLost"])
    assert "--without commander" in res.output
    res = CliRunner().invoke(cli, ["allocate", spec, "--without", "commander"])
    assert res.exit_code == 0 and "unassigned: Command[1]" in res.output
    res = CliRunner().invoke(cli, ["allocate", spec])
    assert "unassigned: Command[1]" not in res.output


def test_is_not_is_sugar_for_not_is() -> None:
    m = with_props(SMALL, "property A1 : always R is not removed",
                   "property A2 : always not (R is removed)")
    a1, a2 = m.properties
    assert a1.body == a2.body
    assert check(m, "A1").verdict is check(m, "A2").verdict
