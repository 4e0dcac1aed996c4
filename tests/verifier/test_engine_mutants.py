"""Seeded bugs in the code `run` executes - the fast propagation path, instantiation,
trigger application - and in the prover's verdicts. Default `verify` (the induction plus
its engine check) must catch every one, and never print PROVED beside a counterexample.
docs/verifier.md's mutant table lists which test catches which bug."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import z3

from gmodsctl.parse import parse_model
from gmodsctl.runtime.engine import GoalEngine
from gmodsctl.runtime.instance import Instance
from gmodsctl.semantics.readings import CORRECTED
from verifier.run import Options, verify_model
from verifier.z3api import Prover, Verdict

CHAIN = parse_model("""model chain
goal L0(k) and {
    goal L1(k) and {
        goal L2(k) and {
            goal L3(k) and {
                goal L4(k)
            }
        }
    }
}
""")

BRANCH = parse_model("""model branch
goal Root(k) and {
    goal A and {
        goal Src
    }
    goal B(k) and {
        goal C(k)
    }
}
trigger t(k) : Src -> B
""")


def verdicts(model: object) -> dict[str, Verdict]:
    rep = verify_model(model, "<m>", CORRECTED, Options(czm=False))  # type: ignore[arg-type]
    return {s.constraint: s.verdict for s in rep.summaries}


def caught(model: object) -> bool:
    v = verdicts(model)
    return Verdict.VIOLATED in v.values() and all(
        x is not Verdict.PROVED for c, x in v.items() if c != "C5.1")


def test_unmodified_engine_is_proved_with_the_engine_check() -> None:
    for m in (CHAIN, BRANCH):
        rep = verify_model(m, "<m>", CORRECTED, Options(czm=False))
        assert rep.bmc is not None and rep.bmc.engine_check
        assert rep.bmc.counterexample is None
        assert all(s.verdict is Verdict.PROVED for s in rep.summaries)


def _skipping_fast_path(self: GoalEngine, g1: Instance, changed: dict[str, str],
                        res: object) -> None:
    """The corrected fast path, but nodes three or more levels below g1 are skipped."""
    stack: list[tuple[Instance, dict[str, str], int]] = [
        (c, changed, 1) for c in reversed(g1.children)]
    while stack:
        node, incoming, level = stack.pop()
        if level >= 3:
            continue
        out = {k: v for k, v in incoming.items() if k in node.values and k not in node.trig}
        if not out:
            continue
        node.values.update(out)
        res.changed[node.id] = out  # type: ignore[attr-defined]
        stack.extend((c, out, level + 1) for c in reversed(node.children))


def test_fast_path_that_skips_deep_nodes_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(GoalEngine, "_propagate_corrected", _skipping_fast_path)
    assert caught(CHAIN)


def test_new_instance_ignoring_its_trigger_value_is_caught(
        monkeypatch: pytest.MonkeyPatch) -> None:
    real = GoalEngine._new

    def ignore_first(self: GoalEngine, spec: str, parent: Instance | None,
                     trig: dict[str, str], trigger: str) -> Instance:
        inst = real(self, spec, parent, trig, trigger)
        keys = self.model.goal(spec).keys
        if keys and parent is not None and keys[0] in trig and keys[0] in parent.values:
            inst.values[keys[0]] = inst.init[keys[0]] = parent.values[keys[0]]
        return inst

    monkeypatch.setattr(GoalEngine, "_new", ignore_first)
    assert caught(BRANCH)


def test_new_instance_inheriting_from_the_root_is_caught(
        monkeypatch: pytest.MonkeyPatch) -> None:
    real = GoalEngine._new

    def from_root(self: GoalEngine, spec: str, parent: Instance | None,
                  trig: dict[str, str], trigger: str) -> Instance:
        inst = real(self, spec, parent, trig, trigger)
        root = self.root
        for node in _subtree(inst):
            if root is not None and node is not root:
                for k in node.values:
                    if k not in node.trig and k in root.values:
                        node.values[k] = node.init[k] = root.values[k]
        return inst

    monkeypatch.setattr(GoalEngine, "_new", from_root)
    assert caught(BRANCH)


def _subtree(inst: Instance) -> Iterator[Instance]:
    yield from inst.subtree()


def test_a_counterexample_beside_a_proof_is_a_loud_verifier_bug(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(GoalEngine, "_propagate_corrected", _skipping_fast_path)
    rep = verify_model(CHAIN, "<m>", CORRECTED, Options(czm=False))
    bad = [s for s in rep.summaries if s.verdict is Verdict.VIOLATED]
    assert bad and "bug in gmodsctl" in bad[0].detail
    assert not any(o.verdict is Verdict.PROVED for o in rep.induction.obligations)


# ---- a real z3 unknown ------------------------------------------------------------------
def hard() -> tuple[list[object], object]:
    """x ** x is outside what z3 decides: it answers unknown at once, whatever the
    machine's load (a timeout would make the test depend on it)."""
    x = z3.Real("x")
    return [x > 1], x ** x != 3


def test_a_real_solver_unknown_is_unknown_never_proved() -> None:
    """z3 itself answers unknown; the prover says unknown, in both of its queries."""
    hyps, goal = hard()
    out = Prover().prove(hyps, goal, check_vacuity=True)
    assert out.verdict is Verdict.UNKNOWN and out.reason, out
    sat = Prover().satisfiable(*hyps, z3.Not(goal))
    assert sat.verdict is Verdict.UNKNOWN


def test_a_prover_that_maps_unknown_to_proved_is_caught(
        monkeypatch: pytest.MonkeyPatch) -> None:
    real = Prover._check

    def optimistic(self: Prover, *fs: object) -> tuple[object, object]:
        r, extra = real(self, *fs)
        return (z3.unsat, None) if r == z3.unknown else (r, extra)

    monkeypatch.setattr(Prover, "_check", optimistic)
    hyps, goal = hard()
    out = Prover().prove(hyps, goal)
    assert out.verdict is Verdict.PROVED  # what test_a_real_solver_unknown_... rejects


# ---- C5.1: an extra key on an untriggered child ---------------------------------------
EXTRA = parse_model("""model extra
goal Root(k) and {
    goal Child(k, j)
}
""")


def test_c51_rejects_an_extra_key_on_an_untriggered_child() -> None:
    """A C5.1 check that accepts Child's key j (Root lacks it, no trigger supplies it)
    fails this test: both check and verify's C5.1 must name it."""
    from gmodsctl.check.checkers import check_model
    from verifier.spec import c51_obligations

    diags = [d for d in check_model(EXTRA) if d.code == "C5.1"]
    assert len(diags) == 1 and "'j'" in diags[0].message
    bad = [o for o in c51_obligations(EXTRA, CORRECTED.c51) if o.verdict is not Verdict.PROVED]
    assert len(bad) == 1 and "j" in bad[0].detail
    rep = verify_model(EXTRA, "<m>", CORRECTED, Options(czm=False))
    assert rep.summaries[0].constraint == "C5.1"
    assert rep.summaries[0].verdict is Verdict.VIOLATED


def test_deep_differential_sees_the_skipping_fast_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """What tests/runtime/test_differential.py's deep trees compare, on the chain."""
    from gmodsctl.runtime import Engine

    monkeypatch.setattr(GoalEngine, "_propagate_corrected", _skipping_fast_path)
    fast, slow = Engine(CHAIN), Engine(CHAIN)
    slow.fast_path = False
    for e in (fast, slow):
        e.start({"k": "a"})
        e.modify("L0[1]", {"k": "b"})
    assert fast.snapshot() != slow.snapshot()


# ---- several keys at once: the fast path's own branch (issue 28) ------------------------
TEAM = parse_model("""model team
goal Root(k1, k2) and {
    goal Control(k1)
    goal Team(k1, k2) and {
        goal Lead(k1, k2)
    }
}
trigger team(k2) : Control -> Team
""")


def _passing_untaken_keys(self: GoalEngine, g1: Instance, changed: dict[str, str],
                          res: object) -> None:
    """The seeded bug: with several keys, a child passes on to its children the keys it
    did not take itself (its trigger supplied them)."""
    stack = [(c, changed) for c in reversed(g1.children)]
    while stack:
        node, incoming = stack.pop()
        out = {k: v for k, v in incoming.items() if k in node.values and k not in node.trig}
        if not out:
            continue
        node.values.update(out)
        res.changed[node.id] = out  # type: ignore[attr-defined]
        nxt = out if len(incoming) == 1 else incoming
        stack.extend((c, nxt) for c in reversed(node.children))


def test_several_key_fast_path_bug_is_caught_by_verify(monkeypatch: pytest.MonkeyPatch
                                                       ) -> None:
    assert all(v is Verdict.PROVED for v in verdicts(TEAM).values())
    monkeypatch.setattr(GoalEngine, "_propagate_corrected", _passing_untaken_keys)
    assert caught(TEAM)


def test_several_key_fast_path_bug_is_caught_by_the_differential(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The fixed example of the issue, as the differential test compares it."""
    from gmodsctl.runtime import Engine

    monkeypatch.setattr(GoalEngine, "_propagate_corrected", _passing_untaken_keys)
    fast, slow = Engine(TEAM), Engine(TEAM)
    slow.fast_path = False
    for e in (fast, slow):
        e.start({"k1": "a", "k2": "b"})
        e.event("team", {"k2": "t"}, "Control[1]")
        e.modify("Root[1]", {"k1": "z", "k2": "y"})
    assert fast.snapshot() != slow.snapshot()


def test_several_key_bug_is_found_by_the_random_differential(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from tests.runtime.test_differential import test_fast_path_equals_generic_rules

    monkeypatch.setattr(GoalEngine, "_propagate_corrected", _passing_untaken_keys)
    with pytest.raises(AssertionError):
        test_fast_path_equals_generic_rules()
