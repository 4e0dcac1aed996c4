"""The search's state signatures (verifier/props.py): the hot path's patched signature after
an achieve or fail equals the full one, on seeded walks of every spec's menu."""

from __future__ import annotations

import random

import pytest

from gmodsctl.parse import parse_model_file
from gmodsctl.runtime.engine import Refused
from gmodsctl.semantics.readings import CORRECTED, GMODS_2_1_02
from gmodsctl.trace.run import apply
from tests.conftest import ROOT
from verifier.props import SETTLES, PropertySearch, clone, settled_signature, signature

SPECS = sorted((ROOT / "specs").glob("*.gmods"))


@pytest.mark.parametrize("sem", [CORRECTED, GMODS_2_1_02], ids=lambda s: s.name)
@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_settled_signature_is_the_signature(path, sem) -> None:  # type: ignore[no-untyped-def]
    m = parse_model_file(path)
    search = PropertySearch(m, sem, m.properties[0])
    fixed = frozenset(search.fixed)
    rng = random.Random(7)
    settled = 0
    for _walk in range(8):
        e = search.initial()
        for _step in range(30):
            ops = list(search.menu(e))
            if not ops:
                break
            op = rng.choice(ops)
            before = signature(e, fixed)
            e2 = clone(e)
            try:
                res = apply(e2, op)
            except Refused:
                continue
            if isinstance(op, SETTLES):
                assert settled_signature(before, e2, res) == signature(e2, fixed), op
                settled += 1
            e = e2
    assert settled > 0
