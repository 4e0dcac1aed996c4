"""The instance-model rules of docs/semantics.md, one behaviour per test."""

from __future__ import annotations

import pytest

from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine, Refused, State
from gmodsctl.runtime.constraints import check_instances
from gmodsctl.semantics.readings import semantics

FIG_5_25 = """
model fig525
goal G0(k1) and {
    goal Control(k1)
    goal G1(k1)
    goal G2(k1) and {
        goal G3(k1)
    }
}
trigger make(k1) : Control -> G2
"""


def engine(text: str, sem: str = "corrected", **kw: object) -> Engine:
    return Engine(parse_model(text), semantics(sem), **kw)  # type: ignore[arg-type]


def test_fig_5_25_trigger_supplied_key_stops_propagation() -> None:
    e = engine(FIG_5_25)
    e.start({"k1": "a"})
    e.event("make", {"k1": "a"}, "Control[1]")
    res = e.modify("G0[1]", {"k1": "b"})
    values = {i: e.instances[i].values["k1"] for i in e.instances}
    assert values == {"G0[1]": "b", "Control[1]": "b", "G1[1]": "b", "G2[1]": "a",
                      "G3[1]": "a"}
    assert set(res.changed) == {"G0[1]", "Control[1]", "G1[1]"}
    assert check_instances(e.model, e.instances.values()) == []


def test_flat_reading_violates_fig_5_25() -> None:
    e = engine(FIG_5_25, "flat")
    e.start({"k1": "a"})
    e.event("make", {"k1": "a"}, "Control[1]")
    e.modify("G0[1]", {"k1": "b"})
    assert e.instances["G3[1]"].values["k1"] == "b"   # jumped over G2's trigger key
    found = check_instances(e.model, e.instances.values())
    assert [(v.constraint, v.instance) for v in found] == [("C5.3", "G3[1]"), ("C5.5", "G3[1]")]


def test_naming_and_creation_order() -> None:
    e = engine(FIG_5_25)
    e.start({"k1": "a"})
    for v in "xyz":
        e.event("make", {"k1": v}, "Control[1]")
    assert [i for i in e.instances if i.startswith("G2")] == ["G2[1]", "G2[2]", "G2[3]"]
    assert e.instances["G3[2]"].values == {"k1": "y"}


def test_modify_unknown_key_is_refused_unless_lenient() -> None:
    e = engine(FIG_5_25)
    e.start({"k1": "a"})
    before = e.snapshot()
    with pytest.raises(Refused, match="no key 'k9'"):
        e.modify("G0[1]", {"k1": "b", "k9": "c"})
    assert e.snapshot() == before
    lenient = engine(FIG_5_25, lenient=True)
    lenient.start({"k1": "a"})
    res = lenient.modify("G0[1]", {"k1": "b", "k9": "c"})
    assert lenient.instances["G0[1]"].values == {"k1": "b"}
    assert any("k9" in msg for msg in res.messages)


def test_mod_records_only_addressed_modifications() -> None:
    e = engine(FIG_5_25)
    e.start({"k1": "a"})
    e.modify("G0[1]", {"k1": "b"})
    assert e.instances["G0[1]"].mod == {"k1": "b"}
    assert e.instances["G1[1]"].mod == {}
    assert e.instances["G1[1]"].init == {"k1": "a"}


def test_final_descendants_still_receive_propagation() -> None:
    e = engine(FIG_5_25)
    e.start({"k1": "a"})
    e.achieve("G1[1]")
    e.modify("G0[1]", {"k1": "b"})
    assert e.instances["G1[1]"].values["k1"] == "b"
    with pytest.raises(Refused, match="final goal"):
        e.modify("G1[1]", {"k1": "c"})


def test_domain_is_enforced() -> None:
    e = engine("""model d
goal R and { goal C  goal T(kind in {"a", "b"}) }
trigger t(kind) : C -> T""")
    e.start({})
    with pytest.raises(Refused, match="outside its domain"):
        e.event("t", {"kind": "z"}, "C[1]")
    e.event("t", {"kind": "a"}, "C[1]")
    with pytest.raises(Refused, match="outside its domain"):
        e.modify("T[1]", {"kind": "q"})


def test_supervisor_create_inherits_and_uses_explicit_values() -> None:
    e = engine(FIG_5_25)
    e.start({"k1": "a"})
    e.create("G2", {}, "G0[1]")
    assert e.instances["G2[1]"].values == {"k1": "a"}
    assert e.instances["G2[1]"].trig == {}
    e.create("G2", {"k1": "q"}, "G0[1]")
    assert e.instances["G2[2]"].trig == {"k1": "q"}
    with pytest.raises(Refused, match="not a subgoal"):
        e.create("G3", {}, "G0[1]")


def test_precedes_waits_for_producers() -> None:
    e = engine("""model p
goal R and { goal A  goal B(x)  goal C }
trigger b(x) : A -> B
B precedes C""")
    e.start({})
    assert e.instances["C[1]"].state is State.TRIGGERED  # A could still create B
    e.event("b", {"x": "1"}, "A[1]")
    e.achieve("A[1]")
    c = e.instances["C[1]"]
    assert c.state is State.TRIGGERED  # B[1] is live
    e.achieve("B[1]")
    assert e.instances["C[1]"].state.value == "active"


def test_and_goal_with_failed_child_fails_and_obviates() -> None:
    e = engine(FIG_5_25)
    e.start({"k1": "a"})
    e.fail("G1[1]")
    assert e.instances["G0[1]"].state is State.FAILED
    assert e.instances["Control[1]"].state is State.OBVIATED


def test_assignment_validity_and_reorganization() -> None:
    e = engine("""model o
goal R and { goal C  goal W(n) }
trigger w(n) : C -> W
capability work
role Worker { achieves W requires work }
agent a1 { possesses work = 1 }
agent a2 { possesses work = 0.5 }
agent idle { possesses work = 0 }""")
    e.start({})
    e.event("w", {"n": "1"}, "C[1]")
    with pytest.raises(Refused, match="goodness is 0"):
        e.assign("idle", "W[1]")
    e.assign("a1", "W[1]")
    res = e.set_value("a1", "possesses", "work", 0)
    assert [a.agent for a in e.assigned_to("W[1]")] == ["a2"]
    assert ("a1", "W[1]") in res.notified and ("a2", "W[1]") in res.notified
    e.reorganize = None
    e.remove_agent("a2")
    assert e.assigned_to("W[1]") == []


@pytest.mark.parametrize("value", [float("inf"), float("nan"), 7.0, -3.0])
def test_add_agent_refuses_values_set_refuses(value: float) -> None:
    """(issue 28) `add agent x { possesses c = 1e999 }` was accepted."""
    from gmodsctl.parse import parse_model as _parse
    from gmodsctl.runtime import Engine as _Engine
    from gmodsctl.runtime import Refused as _Refused

    m = _parse("model m\ngoal G\ncapability c\nattribute q : quality\n"
               "attribute n : quantity\nrole R { achieves G requires c }\n")
    e = _Engine(m)
    for pos, has in (({"c": value}, {}), ({}, {"q": value}),
                     ({}, {"n": value}) if value != 7.0 else ({}, {"n": -1.0})):
        with pytest.raises(_Refused):
            e.add_agent("x", None, pos, has)
        assert "x" not in e.org.agents
    e.add_agent("x", None, {"c": 0.5}, {"n": 1e300})
    with pytest.raises(_Refused):
        e.set_value("x", "has", "n", float("inf"))
