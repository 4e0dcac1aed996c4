"""Symmetry reduction of the property search (verifier/props.py canonical_signature):
states equal up to instance numbering meet, and the verdicts, depths and counterexample
lengths are those of the search without it."""

from __future__ import annotations

from pathlib import Path

import pytest

from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import CORRECTED
from tests.conftest import ROOT
from verifier.props import PropertySearch, canonical_signature, signature

SPECS = sorted((ROOT / "specs").glob("*.gmods"))

TWO = """model two
goal Root and {
    goal Control
    goal Area(area) and { goal Survey(area) goal Report(area) }
}
trigger open(area) : Control -> Area
Survey precedes Report
property P : always forall r in Report: r is active => parent(r) is active
"""


def test_the_order_of_symmetric_creations_does_not_matter() -> None:
    m = parse_model(TWO)
    s = PropertySearch(m, CORRECTED, m.properties[0])
    fixed = frozenset(s.fixed)
    a, b = s.initial(), s.initial()
    for e in (a, b):
        e.start({})
    a.event("open", {"area": "x"}, "Control[1]")
    a.event("open", {"area": "y"}, "Control[1]")
    a.achieve("Survey[1]")
    b.event("open", {"area": "y"}, "Control[1]")
    b.event("open", {"area": "x"}, "Control[1]")
    b.achieve("Survey[2]")               # the same area's survey, numbered the other way
    assert signature(a, fixed) != signature(b, fixed)
    assert canonical_signature(a, fixed) == canonical_signature(b, fixed)
    # a different state (the other area's survey achieved) stays apart... up to renaming
    c = s.initial()
    c.start({})
    c.event("open", {"area": "x"}, "Control[1]")
    c.event("open", {"area": "y"}, "Control[1]")
    c.fail("Survey[1]")
    assert canonical_signature(a, fixed) != canonical_signature(c, fixed)


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_same_answers_with_and_without_symmetry(path: Path) -> None:
    m = parse_model_file(path)
    for p in m.properties:
        if p.kind not in ("always", "never", "possible"):
            continue
        runs = []
        for sym in (True, False):
            search = PropertySearch(m, CORRECTED, p, depth=4, budget_s=60, windows=False)
            search.symmetry = sym
            runs.append(search.run())
        on, off = runs
        assert (on.verdict, on.complete_depth, len(on.ops or ())) == \
            (off.verdict, off.complete_depth, len(off.ops or ())), p.name
        assert on.states <= off.states


NUMBERS = """model numbers
goal Root and {
    goal Control
    goal Task(distance: number in [0, 100])
}
trigger order(distance) : Control -> Task
property Middle : never exists t in Task: t.distance > 40 and t.distance < 60
"""


def test_a_representative_number_is_never_renamed() -> None:
    """50 (the range's midpoint) is the only violating value; it becomes a value the
    signature keeps only when the menu first asks for Task's domain. Were it renamed, the
    state with 50 would meet the state with 0 (both '#0') and the violation be lost."""
    m = parse_model(NUMBERS)
    r = PropertySearch(m, CORRECTED, m.properties[0], depth=3, windows=False).run()
    assert r.verdict.value == "violated", r.verdict
    assert any('distance="50"' in str(op) or "50" in str(op) for op in r.ops or ())
