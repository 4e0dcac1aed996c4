"""Unbounded proofs of state properties over windows (verifier/stateproof.py, issue 23):
every shipped always/never property is proved with a certificate that proves it again on
its own; a property false beyond the search's bound is never proved; a lemma that is not
inductive is never assumed; the creation obligations are not optional (seeded)."""

from __future__ import annotations

from typing import Any

import pytest

from gmodsctl.model import Model
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import semantics
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.printer import op_text
from gmodsctl.trace.run import run_trace
from tests.conftest import ROOT
from verifier import stateproof as SP
from verifier.props import PropertySearch, PropVerdict, check_property

SPECS = sorted((ROOT / "specs").glob("*.gmods"))


def window_properties() -> list[tuple[str, str]]:
    out = []
    for path in SPECS:
        m = parse_model_file(path)
        for p in m.properties:
            if p.kind in ("always", "never") and p.expected is None and not p.lemma:
                try:
                    SP.normalise(m, p)
                except SP.Unsupported:
                    continue
                out.append((path.name, p.name))
    return out


CASES = window_properties()


def test_the_shipped_properties_of_the_window_shape_are_many() -> None:
    assert len(CASES) >= 9


@pytest.mark.parametrize(("spec", "name"), CASES)
def test_proved_and_the_certificate_alone_proves_it_again(spec: str, name: str) -> None:
    text = (ROOT / "specs" / spec).read_text(encoding="utf-8")
    m = parse_model(text)
    prop = next(p for p in m.properties if p.name == name)
    sp = SP.prove(m, prop)
    assert sp.proved, sp.cti
    lemmas = "".join(f"lemma {name}_L{i} : {c.text}\n"
                     for i, c in enumerate(sp.certificate, start=1))
    m2 = parse_model(text + lemmas)
    prop2 = next(p for p in m2.properties if p.name == name)
    again = SP.prove(m2, prop2, [p for p in m2.properties if p.lemma], use_templates=False)
    assert again.proved, (lemmas, again.cti)
    # without the lemmas and without templates, only a property inductive by itself holds
    alone = SP.prove(m, prop, (), use_templates=False)
    assert alone.proved == (not sp.certificate)


DEEP = parse_model("""
model deep
goal Root and {
    goal S0
""" + "".join(f"    goal S{i}\n" for i in range(1, 10)) + "}\n" +
    "".join(f"trigger t{i} : S{i - 1} -> S{i}\n" for i in range(1, 10)) + """
property Late : never exists x in S9: x is active
""")


def test_a_property_false_only_beyond_the_bound_is_never_proved() -> None:
    prop = DEEP.properties[0]
    sp = SP.prove(DEEP, prop)
    assert not sp.proved and sp.cti is not None and sp.cti.reached
    r = check_property(DEEP, semantics("corrected"), prop, depth=6)
    assert r.verdict is PropVerdict.BOUNDED
    assert r.cti is not None and "not inductive" in r.summary()
    # the window before has an S9 instance, which takes ten operations: the search to
    # depth 6 reached no state like it, and says so
    assert r.cti["search_reached"] is False
    assert any("the bounded search reached no state with that window" in n
               for n in r.notes)
    # and it is false, after ten operations
    ops = "start\n" + "".join(f"event t{i} by S{i - 1}[1]\n" for i in range(1, 10))
    trace = parse_trace(ops + "expect property Late\n", "<deep>")
    rep = run_trace(trace, DEEP, semantics("corrected"), keep_going=True)
    assert [s.ok for s in rep.steps] == [True] * 10 + [False]


CMS = (ROOT / "specs/cms.gmods").read_text(encoding="utf-8")


def test_a_lemma_that_is_not_inductive_is_never_assumed() -> None:
    # "every review is achieved" would make ReviewAfterPartition trivial; it is false
    m = parse_model(CMS + "lemma Bogus : always forall x in ReviewPaper: x is achieved\n")
    prop = next(p for p in m.properties if p.name == "ReviewAfterPartition")
    sp = SP.prove(m, prop, [p for p in m.properties if p.lemma], use_templates=False)
    assert not sp.proved and sp.cti is not None
    r = check_property(m, semantics("corrected"), next(p for p in m.properties
                                                        if p.name == "Bogus"))
    assert r.verdict is PropVerdict.VIOLATED


BORN = parse_model("""
model born
goal Root and {
    goal A
    goal B(k)
}
trigger b(k) : A -> B
property Done : always forall x in B: x is final
""")


def test_the_creation_obligations_are_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    """Seeded bug: a Houdini without the creation obligations proves a property that
    every new B breaks (the step alone preserves 'x is final')."""
    norm = SP.normalise(BORN, BORN.properties[0])
    ab = SP.abstraction(BORN, norm.anchor)

    def run() -> Any:
        h = SP.Houdini(ab, [SP.Lemma(norm.anchor, norm.formula)])
        return h.run(0, set())
    _, cti = run()
    assert cti is not None and cti.operation.startswith("created by")
    real = SP.Houdini._obligations
    monkeypatch.setattr(SP.Houdini, "_obligations",
                        lambda self, a: [o for o in real(self, a) if o[0] == "operation"])
    _, cti = run()
    assert cti is None          # the seeded induction would call it proved


def test_shapes_outside_the_window_are_not_attempted() -> None:
    m: Model = parse_model_file(ROOT / "specs/ied.gmods")
    prop = next(p for p in m.properties if p.name == "NoSharedSector")
    with pytest.raises(SP.Unsupported):
        SP.normalise(m, prop)


def test_an_engine_that_breaks_a_relation_demotes_the_proof(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Seeded engine bug: a removal leaves the removed goal's subtree live. The window
    proof of "a patrol is active only under an active area" reasons with the relations,
    so it alone would still say proved; the conformance walk that verify runs beside it
    sees the engine break them, and the verdict is not proved."""
    from gmodsctl.runtime.engine import GoalEngine
    from gmodsctl.runtime.instance import State
    from verifier import conformance as C

    real = GoalEngine._finish

    def shallow(self: GoalEngine, inst: Any, state: State, only_self: bool = False) -> None:
        real(self, inst, state, only_self or state is State.REMOVED)
    m = parse_model_file(ROOT / "specs/ied.gmods")
    prop = next(p for p in m.properties if p.name == "PatrolInArea")
    assert check_property(m, semantics("corrected"), prop).verdict is PropVerdict.PROVED
    monkeypatch.setattr(GoalEngine, "_finish", shallow)
    sp = SP.prove(m, prop)
    assert sp.proved                                   # the relations are unchanged ...
    search = PropertySearch(m, semantics("corrected"), prop, windows=False)
    assert C.check(m, sp.used, search, walks=40)[1] is not None
    r = check_property(m, semantics("corrected"), prop)
    assert r.verdict is not PropVerdict.PROVED, r.notes     # ... the engine is not


def test_assuming_names_the_lemmas_a_proof_may_use() -> None:
    """`property ... assuming L1, L2`: only those lemmas; the certificate's lemmas all
    named prove it again, one of them alone does not."""
    prop = next(p for p in parse_model(CMS).properties if p.name == "ReviewAfterPartition")
    sp = SP.prove(parse_model(CMS), prop)
    assert len(sp.certificate) >= 2
    lemmas = "".join(f"lemma C{i} : {c.text}\n" for i, c in enumerate(sp.certificate))
    names = [f"C{i}" for i in range(len(sp.certificate))]

    def verdict(assuming: list[str]) -> PropVerdict:
        text = CMS.replace("property ReviewAfterPartition : always forall r in ReviewPaper:\n"
                           "    r is live => PartitionPapers is achieved",
                           "property ReviewAfterPartition : always forall r in ReviewPaper:\n"
                           "    r is live => PartitionPapers is achieved assuming "
                           + ", ".join(assuming))
        m = parse_model(text + lemmas)
        p = next(q for q in m.properties if q.name == "ReviewAfterPartition")
        assert p.assuming == tuple(assuming)
        return check_property(m, semantics("corrected"), p, templates=False).verdict
    assert verdict(names) is PropVerdict.PROVED
    assert verdict(names[:1]) is not PropVerdict.PROVED


SHORT = """model short
goal Root and { goal A goal B }
trigger go : A -> B
property NeverDone : never exists b in B: b is achieved
"""


def test_a_reached_cti_is_a_trace_and_one_more_operation_is_a_counterexample() -> None:
    m = parse_model(SHORT)
    r = check_property(m, semantics("corrected"), m.properties[0], depth=2)
    assert r.cti is not None and r.cti["search_reached"] is True
    assert r.cti["trace"] == ["start", "event go by A[1]"]
    # the trace reaches the CTI's state before; one operation past the bound breaks it
    assert r.verdict is PropVerdict.VIOLATED and r.complete_depth == 2
    assert len(r.ops or ()) == 4                       # start, event, achieve, expect
    text = "\n".join(op_text(o) for o in r.ops or ()) + "\n"
    rep = run_trace(parse_trace(text, "<short>"), m, semantics("corrected"), keep_going=True)
    assert [s.ok for s in rep.steps] == [True, True, True, False]
