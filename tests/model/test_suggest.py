"""``closest`` drops candidates by length before difflib sees them: the answer must be
the one difflib gives over the whole pool (a sorted pool, best ratio then greatest name,
else a case-only difference, the last in sorted order)."""

from __future__ import annotations

import difflib

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.model import suggest
from gmodsctl.model.suggest import closest

NAME = st.text(alphabet="abAB_x1", max_size=8)


def _difflib_over_all(name: str, candidates: list[str]) -> str | None:
    pool = sorted(set(candidates) - {name})
    found = difflib.get_close_matches(name, pool, n=1, cutoff=0.75)
    if found:
        return found[0]
    return {c.lower(): c for c in pool}.get(name.lower())


@settings(max_examples=400, deadline=None)
@given(NAME, st.lists(NAME, max_size=14))
def test_closest_is_difflib_over_the_whole_pool(name: str, pool: list[str]) -> None:
    assert closest(name, pool) == _difflib_over_all(name, pool)


def test_a_misspelt_goal_among_ten_thousand() -> None:
    pool = [f"Task{t}_{i}" for t in range(1000) for i in range(10)] + ["Lead0"]
    assert closest("Laed0", pool) == "Lead0"
    assert closest("Task12_3", pool) == "Task912_3"   # never itself
    assert closest("task12_3", pool) == "Task12_3"


@settings(max_examples=400, deadline=None)
@given(NAME, st.lists(NAME, max_size=30))
def test_the_indexed_pool_is_difflib_over_the_whole_pool(name: str, pool: list[str]) -> None:
    """Every pool through the character index (large pools take it): the same answer,
    the pruning by ``quick_ratio`` and the early stop included."""
    was = suggest.INDEX_FROM
    suggest.INDEX_FROM = 0
    suggest._POOLS.clear()
    suggest._ASKED.clear()
    suggest._LAST.clear()
    other = name + "q"
    try:
        want = _difflib_over_all(name, pool)
        assert closest(name, pool) == want          # asked once: counted
        assert closest(other, pool) == _difflib_over_all(other, pool)   # indexed
        assert frozenset(pool) in suggest._POOLS
        assert closest(name, pool) == want          # again: through the index
    finally:
        suggest.INDEX_FROM = was


def test_a_large_pool_is_indexed_once() -> None:
    pool = [f"Goal{i}x{i % 7}" for i in range(3000)]
    suggest._POOLS.clear()
    suggest._ASKED.clear()
    suggest._LAST.clear()
    assert closest("Gaol12x5", pool) == _difflib_over_all("Gaol12x5", pool)
    assert not suggest._POOLS                 # asked once: not indexed
    # the same name again (a diagnostic's message, then its quick fix): answered, and
    # still not indexed
    assert closest("Gaol12x5", frozenset(pool)) == _difflib_over_all("Gaol12x5", pool)
    assert not suggest._POOLS
    assert closest("Goal12x55", list(reversed(pool))) == \
        _difflib_over_all("Goal12x55", pool)
    assert closest("Goal1x2", pool) == _difflib_over_all("Goal1x2", pool)
    assert len(suggest._POOLS) == 1           # the same pool, in another order


def test_the_early_stop_keeps_a_tie_of_a_greater_name() -> None:
    """'aaba' has the higher bound (quick_ratio 1.0) and is tried first; 'aabb' reaches
    only its bound, 0.75, the same ratio as 'aaba': the greater name wins the tie, so
    the search must not stop at a bound equal to the best ratio."""
    was = suggest.INDEX_FROM
    suggest.INDEX_FROM = 0
    suggest._ASKED.clear()
    suggest._LAST.clear()
    try:
        assert _difflib_over_all("aaab", ["aaba", "aabb"]) == "aabb"
        assert closest("aaab", ["aaba", "aabb"]) == "aabb"      # counted
        assert closest("zzz", ["aaba", "aabb"]) is None          # (a second name)
        assert closest("aaab", ["aaba", "aabb"]) == "aabb"      # indexed
    finally:
        suggest.INDEX_FROM = was
