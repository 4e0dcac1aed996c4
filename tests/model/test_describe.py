"""``goal_facts`` answers from the model's indexes (a page describes every goal, so a
scan per goal made it quadratic): over every corpus model, each goal's facts equal the
scans' (the definitions the indexes replace), orders included."""

from __future__ import annotations

from gmodsctl.model import Model
from gmodsctl.model.describe import goal_facts, goals_named_by
from gmodsctl.parse import parse_model
from tests.conftest import model_texts


def _scanned(m: Model, name: str) -> tuple[object, ...]:
    ins = m.triggers_to.get(name, ()) + tuple(t for t in m.triggers
                                              if not t.positive and t.target == name)
    leaf = not m.goal_index[name].children
    return (tuple((t.event, t.arrow, t.source) for t in ins),
            tuple(p.before for p in m.precedes if p.after == name),
            tuple(p.after for p in m.precedes if p.before == name),
            tuple(r.name for r in m.roles if name in r.achieves) if leaf else (),
            tuple(p.name for p in m.properties
                  if p.body is not None and name in goals_named_by(m, p.body)))


def test_goal_facts_equal_the_scans_over_the_corpus() -> None:
    seen = 0
    for text in model_texts():
        m = parse_model(text)
        for name in m.goal_index:
            f = goal_facts(m, name)
            assert (f.triggers_in, f.preceded_by, f.precedes, f.achieved_by,
                    f.properties) == _scanned(m, name), name
            seen += 1
    assert seen > 200


def test_roles_by_goal_lists_each_role_once_in_order() -> None:
    m = parse_model("model m\ngoal R and {\n  goal A\n  goal B\n}\n"
                    "role Y { achieves B, A, A }\nrole X { achieves A }\n")
    assert [r.name for r in m.roles_achieving("A")] == ["Y", "X"]
    assert [r.name for r in m.roles_achieving("B")] == ["Y"]
    assert m.roles_achieving("R") == []
