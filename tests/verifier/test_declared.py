"""Inductive proofs from declared domains and types (verifier/declared.py): PROVED for
any number of instances and any trace length exactly when every declared value satisfies
the body; never for bodies that read anything else; and a seeded engine bug (a copy left
unchecked) is caught by the bounded search that runs beside the proof."""

from __future__ import annotations

import pytest

from gmodsctl.model import Model
from gmodsctl.model.prop import Property
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import CORRECTED, GMODS_2_1_02, MUTANTS
from tests.conftest import ROOT
from verifier.declared import proof
from verifier.props import PropVerdict, check_property

BASE = """model declared
goal Root(d, level) and {
    goal G(d : number in [0, 1], level in {"LOW", "HIGH"}, flag : bool)
}
trigger g(flag) : Root -> G
"""


def prop(body: str) -> tuple[Model, Property]:
    m = parse_model(BASE + f"property P : {body}\n")
    return m, m.properties[0]


@pytest.mark.parametrize("body, proved", [
    ("always forall x in G: x.d >= 0 and x.d <= 1", True),
    ("always forall x in G: x.level == \"LOW\" or x.level == \"HIGH\"", True),
    ("never exists x in G: x.d > 1", True),
    ("always forall x in G: x.flag or not x.flag", True),
    ("always forall x in G: x.d < 1", False),             # 1 is in the range
    ("always forall x in G: x.d != 0.1", False),          # the double 0.1 is a value
    ("always forall x in G: x.level == \"LOW\"", False),
    ("always forall x in G: x is active => x.d >= 0", False),   # reads a state
    ("always forall x in Root: x.d == \"a\"", False),     # an untyped key
])
def test_proof_exactly_when_every_declared_value_satisfies_the_body(body: str,
                                                                    proved: bool) -> None:
    m, p = prop(body)
    assert (proof(m, p, CORRECTED) is not None) == proved


def test_not_under_readings_that_create_unchecked_values() -> None:
    m, p = prop("always forall x in G: x.d >= 0")
    assert proof(m, p, CORRECTED) is not None
    assert proof(m, p, GMODS_2_1_02) is None            # null for a key with no source
    assert proof(m, p, MUTANTS["fresh-on-create"]) is None


def test_verify_reports_the_shipped_domain_properties_proved() -> None:
    for spec, name in (("retrieval", "DistancesInRange"), ("emergency", "HazardsOnlyInA4")):
        m = parse_model_file(ROOT / f"specs/{spec}.gmods")
        p = next(x for x in m.properties if x.name == name)
        r = check_property(m, CORRECTED, p)
        assert r.verdict is PropVerdict.PROVED and r.proof is not None, (spec, r.summary())
        assert "inductive" in r.summary()


def test_a_seeded_unchecked_copy_is_caught_by_the_search(monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    """The proof leans on the engine's checks; with the check of Function 5.11's copies
    removed, the search beside it finds the violation and the verdict is VIOLATED."""
    from gmodsctl.runtime.engine import Engine

    m = parse_model("""model seeded
goal Root(level) and {
    goal A(level in {"LOW", "HIGH"})
}
property Known : always forall a in A: a.level == "LOW" or a.level == "HIGH"
""")
    p = m.properties[0]
    assert check_property(m, CORRECTED, p).verdict is PropVerdict.PROVED
    monkeypatch.setattr(Engine, "_check_created", lambda self, spec, above, trig: None)
    assert check_property(m, CORRECTED, p).verdict is PropVerdict.VIOLATED


def test_a_possible_state_the_declarations_rule_out_is_impossible() -> None:
    m, p = prop("possible exists x in G: x.d > 1")
    r = check_property(m, CORRECTED, p)
    assert r.verdict is PropVerdict.IMPOSSIBLE and r.proof is not None, r.summary()
    m, p = prop("possible exists x in G: x.d > 0.5")
    assert check_property(m, CORRECTED, p).verdict is PropVerdict.WITNESSED
