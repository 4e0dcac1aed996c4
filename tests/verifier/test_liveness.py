"""Liveness (verifier/liveness.py, issue 23): `eventually P` and `forall r in D: P leads to
Q` under leaf, event or no fairness - lassos that replay, fairness that decides them, and
the ranking argument only where it is sound."""

from __future__ import annotations

from typing import Any

import pytest

from gmodsctl.check.checkers import check_model
from gmodsctl.model import Model
from gmodsctl.model.printer import model_text
from gmodsctl.parse import parse_model
from gmodsctl.semantics.readings import CORRECTED
from gmodsctl.trace import ops as T
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import run_trace
from verifier import liveness as L
from verifier.props import PropVerdict, check_property

BASE = """
model live
goal Root and {
    goal Review(paper)
    goal Submit
}
trigger review(paper) : Submit -> Review
"""


def model(*props: str) -> Model:
    return parse_model(BASE + "".join(p + "\n" for p in props))


def verdict(text: str, depth: int = 6) -> Any:
    m = model(text)
    return check_property(m, CORRECTED, m.properties[0], depth)


def test_the_forms_parse_check_and_print_back() -> None:
    props = ["property A : forall r in Review: r is active leads to r is final",
             "property B : eventually Root is final under event fairness",
             "property C : Submit is active leads to Review is active under no fairness",
             "property D : forall a, b in Review: a is active leads to b is final "
             "under leaf fairness"]
    m = model(*props)
    assert [p.kind for p in m.properties] == ["leadsto", "eventually", "leadsto", "leadsto"]
    assert [p.fair for p in m.properties] == ["leaf", "event", "no", "leaf"]
    assert not [d for d in check_model(m) if d.severity.value == "error"]
    again = parse_model(model_text(m))
    assert [(p.kind, p.fairness, p.body) for p in again.properties] == \
        [(p.kind, p.fairness, p.body) for p in m.properties]


def test_ranking_proves_an_active_leaf_ends_under_leaf_fairness() -> None:
    r = verdict("property A : forall r in Review: r is active leads to r is final")
    assert r.verdict is PropVerdict.PROVED and "ranking" in (r.proof or "")
    # without fairness nothing forces a leaf to end: no ranking proof
    r = verdict("property A : forall r in Review: r is active leads to r is final "
                "under no fairness")
    assert r.verdict is not PropVerdict.PROVED


def replays(r: Any) -> None:
    """The lasso's trace runs on the interpreter, every operation accepted."""
    trace = parse_trace(r.trace_text("live.gmods", "corrected"), "<lasso>")
    rep = run_trace(trace, model(), CORRECTED, keep_going=True)
    assert rep.steps and all(s.ok for s in rep.steps)


def test_a_dead_end_is_a_counterexample_and_replays() -> None:
    r = verdict("property Achieved : eventually Root is achieved")
    assert r.verdict is PropVerdict.VIOLATED and r.loop_start is None
    assert [type(o) for o in r.ops] == [T.Start, T.Fail]
    assert "do nothing more" in r.summary()
    replays(r)


LOOP = ('property Loop : forall r in Review: r is active leads to (r is final or '
        'r.paper == "x")')


def test_without_fairness_the_organization_may_stop() -> None:
    r = verdict(LOOP + " under no fairness")
    assert r.verdict is PropVerdict.VIOLATED and r.loop_start is None
    assert [type(o) for o in r.ops] == [T.Start, T.Event]      # then: nothing more
    replays(r)


CANCEL = parse_model("""
model cancel
goal Root and {
    goal Assign
    goal Review(paper)
    goal Watch
}
trigger review(paper) : Assign -> Review
trigger cancel(paper) : Watch -x Review
property Ends : forall r in Review: r is active leads to r is final under event fairness
""")


def test_a_fair_loop_is_a_counterexample_and_replays() -> None:
    """Event fairness: Watch can always raise `cancel`, so the organization may not stop;
    raising it for another paper forever changes nothing - a fair loop."""
    r = check_property(CANCEL, CORRECTED, CANCEL.properties[0])
    assert r.verdict is PropVerdict.VIOLATED and r.loop_start is not None
    assert r.ops is not None
    loop = r.ops[r.loop_start:]
    assert loop and all(isinstance(o, T.Event) and o.name == "cancel" for o in loop)
    text = r.trace_text("cancel.gmods", "corrected")
    assert text is not None and "// the loop" in text
    rep = run_trace(parse_trace(text, "<lasso>"), CANCEL, CORRECTED, keep_going=True)
    assert all(s.ok for s in rep.steps)


def test_leaf_fairness_rules_out_a_loop_that_keeps_a_leaf_active() -> None:
    r = verdict(LOOP)
    # every loop keeps Review[1] an active leaf: unfair; in a dead end r is final
    assert r.verdict is PropVerdict.BOUNDED and "no fair lasso" in " ".join(r.notes)


def test_a_fairness_check_that_allows_everything_is_caught(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Seeded bug: the search ignores fairness. The leaf-fair property above holds; the
    search then offers the loop of modifications, and the replay - which checks fairness
    on its own - refuses it: unknown, an internal error, never a false counterexample."""
    monkeypatch.setattr(L, "_fair", lambda nodes, g, states, fairness: True)
    monkeypatch.setattr(L, "_walk_fair", lambda nodes, walk, fairness: True)
    r = verdict(LOOP)
    assert r.verdict is PropVerdict.UNKNOWN
    assert any("unfair" in n and "internal error" in n for n in r.notes)


def test_event_fairness_makes_a_waiting_event_happen() -> None:
    # Submit active and able to raise `review` forever: a loop that never raises it is
    # unfair under event fairness, fair under no fairness
    prop = "property S : Submit is active leads to Review is active"
    no = verdict(prop + " under no fairness")
    ev = verdict(prop + " under event fairness")
    assert no.verdict is PropVerdict.VIOLATED
    assert ev.verdict in (PropVerdict.BOUNDED, PropVerdict.VIOLATED)
    if ev.verdict is PropVerdict.VIOLATED:     # then only by a dead end or a fair loop
        assert ev.loop_start is None or any(isinstance(o, T.Event)
                                            for o in ev.ops[ev.loop_start:])


DEADLOCK = parse_model("""
model deadlock
goal Root and {
    goal Outer and { goal Inner }
}
Outer precedes Inner
property Ends : forall o in Outer: o is active leads to o is final
""")


def test_ranking_refuses_a_precedes_cycle_and_the_dead_end_is_found() -> None:
    prop = DEADLOCK.properties[0]
    assert L.ranking(DEADLOCK, prop) is None
    r = check_property(DEADLOCK, CORRECTED, prop)
    assert r.verdict is PropVerdict.VIOLATED and r.loop_start is None


def test_expect_property_refuses_a_liveness_property() -> None:
    m = model("property A : eventually Root is final")
    rep = run_trace(parse_trace("start\nexpect property A\n", "<t>"), m, CORRECTED,
                    keep_going=True)
    assert not rep.steps[-1].ok and "liveness" in (rep.steps[-1].error or "")
