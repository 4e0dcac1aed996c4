"""Random traces: the interpreter never crashes, a refused operation changes nothing,
the runtime checker finds no violation under the corrected semantics, and finds one when
propagation is deliberately broken."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine, Refused
from gmodsctl.runtime.constraints import check_instances
from gmodsctl.runtime.instance import State
from gmodsctl.semantics.readings import MUTANTS, semantics
from tests.conftest import ROOT

MODEL = parse_model("""
model props
goal Root(k1, k2) and {
    goal Control(k1)
    goal Team(k1, k2) and {
        goal Lead(k1, k2)
        goal Member(k1, k2, k3)
    }
    goal Job(k1, k3) or {
        goal Quick(k1, k3)
        goal Slow(k1, k3)
    }
}
trigger team(k2) : Control -> Team
trigger job(k3) : Lead -> Job
trigger member(k3) : Lead -> Member
trigger drop(k3) : Control -x Job
Lead precedes Member
capability work
role Worker { achieves Lead, Member, Quick, Slow, Control requires work }
agent w1 { possesses work = 1 }
agent w2 { possesses work = 0.5 }
""")
IED = parse_model((ROOT / "specs/ied.gmods").read_text(encoding="utf-8"))

VALUES = st.sampled_from(["a", "b", "c", "north", "1"])
KEYS = st.sampled_from(["k1", "k2", "k3", "area", "sector", "location", "zz"])
OPS = st.lists(st.tuples(st.sampled_from(["event", "modify", "create", "remove", "achieve",
                                           "fail", "assign", "unassign", "remove-agent"]),
                         st.integers(0, 50), st.integers(0, 50),
                         st.dictionaries(KEYS, VALUES, max_size=3)), max_size=25)


def apply_random(e: Engine, op: tuple[str, int, int, dict[str, str]]) -> None:
    kind, i, j, values = op
    insts = list(e.instances)
    inst = insts[i % len(insts)]
    spec = e.instances[inst].spec
    if kind == "event":
        trigs = e.model.triggers_from.get(spec, ())
        name = trigs[j % len(trigs)].event if trigs else "nothing"
        keys = trigs[j % len(trigs)].keys if trigs else ()
        e.event(name, {k: values.get(k, "v") for k in keys} if j % 3 else values, inst)
    elif kind == "modify":
        e.modify(inst, values)
    elif kind == "create":
        kids = e.model.children(spec)
        e.create(kids[j % len(kids)] if kids else "Nope", values, inst)
    elif kind == "remove":
        e.remove(inst)
    elif kind == "achieve":
        e.achieve(inst)
    elif kind == "fail":
        e.fail(inst)
    elif kind == "assign":
        e.assign(["w1", "w2", "patroller1", "laptop1", "ghost"][j % 5], inst)
    elif kind == "unassign":
        e.unassign(["w1", "w2", "patroller1"][j % 3], inst)
    else:
        e.remove_agent(["w1", "w2", "patroller1", "ghost"][j % 4])


def start(e: Engine) -> None:
    root = e.model.root
    assert root is not None
    e.start({k: "a" for k in root.keys})


@given(st.sampled_from([MODEL, IED]), OPS)
def test_random_traces(model: object, ops: list[tuple[str, int, int, dict[str, str]]]) -> None:
    e = Engine(model)  # type: ignore[arg-type]
    start(e)
    for op in ops:
        before = e.snapshot()
        try:
            apply_random(e, op)
        except Refused:
            assert e.snapshot() == before, op
        assert check_instances(e.model, e.instances.values()) == [], op


@given(OPS, VALUES)
def test_broken_propagation_is_caught(ops: list[tuple[str, int, int, dict[str, str]]],
                                      new: str) -> None:
    e = Engine(MODEL, semantics("no-propagation"))
    start(e)
    for op in ops:
        try:
            apply_random(e, op)
        except Refused:
            pass
    root = e.instances["Root[1]"]
    inheritors = [c for c in root.children if "k1" in c.values and "k1" not in c.trig
                  and "k1" not in c.mod and c.values["k1"] == root.values["k1"]]
    if not root.live or not inheritors or root.values["k1"] == new + "!":
        return
    try:
        e.modify("Root[1]", {"k1": new + "!"})
    except Refused:
        return
    found = check_instances(e.model, e.instances.values())
    assert any(v.constraint == "C5.3" and v.key == "k1" for v in found)


def test_every_visible_mutant_breaks_a_constraint_somewhere() -> None:
    """A fixed scenario that exercises every seeded bug the constraints can see."""
    for name, sem in MUTANTS.items():
        e = Engine(MODEL, sem)
        e.start({"k1": "a", "k2": "b"})
        e.event("team", {"k2": "t"}, "Control[1]")
        e.event("member", {"k3": "m"}, "Lead[1]")
        try:
            e.modify("Root[1]", {"k1": "z", "k2": "y", "k9": "x"})
        except Refused:
            e.modify("Root[1]", {"k1": "z", "k2": "y"})
        e.modify("Member[1]", {"k3": "n"})
        found = check_instances(e.model, e.instances.values())
        assert bool(found) == sem.visible, (name, found)


@given(st.sampled_from([MODEL, IED]), OPS)
def test_children_counts_equal_a_recount(model: object,
                                         ops: list[tuple[str, int, int, dict[str, str]]]) -> None:
    """The O(1) AND/OR verdict reads counts the engine keeps: they equal a recount of
    every instance's children after every operation, and creation order is `seq`."""
    e = Engine(model)  # type: ignore[arg-type]
    start(e)
    for op in ops:
        try:
            apply_random(e, op)
        except Refused:
            pass
        for g in e.instances.values():
            assert g.live_kids == sum(c.live for c in g.children), g.id
            assert g.failed_kids == sum(c.state is State.FAILED for c in g.children), g.id
            assert g.achieved_kids == sum(c.state is State.ACHIEVED for c in g.children), g.id
        assert [g.seq for g in e.instances.values()] == list(range(len(e.instances)))


@given(st.sampled_from(sorted(MUTANTS)), OPS)
def test_signature_checker_equals_the_rules(name: str,
                                            ops: list[tuple[str, int, int, dict[str, str]]]
                                            ) -> None:
    """The runtime checker's per-signature verdicts equal the shared rules evaluated on
    the values themselves (``constraint_terms``), violations included (seeded readings
    produce them)."""
    from gmodsctl.runtime.constraints import check_instance, constraint_terms
    from gmodsctl.semantics.algebra import PY

    e = Engine(MODEL, semantics(name))
    start(e)
    for op in ops:
        try:
            apply_random(e, op)
        except Refused:
            pass
        for g in e.instances.values():
            want = [(c, k) for c, k, ok in constraint_terms(MODEL, g, PY) if not ok]
            got = [(v.constraint, v.key) for v in check_instance(MODEL, g)]
            assert got == want, g.id
