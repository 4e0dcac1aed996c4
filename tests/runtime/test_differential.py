"""The interpreter's fast corrected propagation equals the generic rule functions
(:func:`gmodsctl.semantics.rules.propagate`) on random trees and modifications."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from gmodsctl.runtime import Engine, Refused
from tests.runtime.test_properties import MODEL, OPS, apply_random, start


@given(OPS, st.lists(st.tuples(st.integers(0, 60), st.dictionaries(
    st.sampled_from(["k1", "k2", "k3"]), st.sampled_from(["x", "y", "a"]), max_size=3)),
    min_size=1, max_size=5))
def test_fast_path_equals_generic_rules(ops: list[tuple[str, int, int, dict[str, str]]],
                                        mods: list[tuple[int, dict[str, str]]]) -> None:
    fast, slow = Engine(MODEL), Engine(MODEL)
    slow.fast_path = False
    for e in (fast, slow):
        start(e)
    for op in ops:
        for e in (fast, slow):
            try:
                apply_random(e, op)
            except Refused:
                pass
    assert fast.snapshot() == slow.snapshot()
    for i, values in mods:
        target = list(fast.instances)[i % len(fast.instances)]
        results = []
        for e in (fast, slow):
            try:
                r = e.modify(target, values)
                results.append((r.changed, sorted(r.explicit), r.affected))
            except Refused as err:
                results.append(("refused", err.reason))
        assert results[0] == results[1]
        assert fast.snapshot() == slow.snapshot()
