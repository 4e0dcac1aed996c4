"""Scores in batches (gmodsctl/allocate/exact_batch.py) are the scalar path's numbers to
the last bit: the same memo, the same optimum and choice with and without batches, and a
seeded drift in the vectorised scores is caught (the batches are dropped, the answer
stays right)."""

from __future__ import annotations

import random
from typing import Any

import numpy as np
import pytest

from gmodsctl.allocate import exact_batch
from gmodsctl.allocate.base import Problem
from gmodsctl.allocate.exact import exact
from gmodsctl.allocate.exact_search import ExactStats
from gmodsctl.czm import vector
from tests.allocate.test_exact_columns import team, team_problem


def _problem(seed: int, held: bool = False) -> Problem:
    rng = random.Random(seed)
    distances = [f"{rng.uniform(1, 10):.3f}" for _ in range(21)]
    # an agent that already holds work: the batches start from its running sums
    return team_problem(team(3, 3, 2), distances, 9,
                        {"capable1": ["4.250", "7.5"]} if held else None)


def _solve(p: Problem, monkeypatch: pytest.MonkeyPatch | None = None
           ) -> tuple[list[tuple[str, str, str, float]], ExactStats, dict[object, float]]:
    memos: list[Any] = []
    from gmodsctl.allocate import exact_search

    real_reset = exact_search.Search.reset

    def keep(self: exact_search.Search, limit: int) -> None:
        memos.append(self.memo)
        real_reset(self, limit)

    mp = monkeypatch or pytest.MonkeyPatch()
    mp.setattr(exact_search.Search, "reset", keep)
    try:
        props = exact(p, random.Random(0))
    finally:
        if monkeypatch is None:
            mp.undo()
    st: ExactStats = p.exact_stats  # type: ignore[attr-defined]
    return [(x.agent, x.role, x.goal, x.goodness) for x in props], st, memos[-1]


@pytest.mark.parametrize("seed, held", [(0, False), (1, False), (2, True)])
def test_batches_give_the_scalar_numbers(seed: int, held: bool,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    batched, st, memo = _solve(_problem(seed, held))
    assert "exact (columns)" in _problem_note(seed, held)
    assert st.batched > 0 and st.batch_mismatches == 0
    monkeypatch.setattr(exact_batch, "MIN_BATCH", 10**9)   # every score by the scalar path
    plain, st2, memo2 = _solve(_problem(seed, held), monkeypatch)
    assert st2.batched == 0
    assert plain == batched and st.best == st2.best and st.proved and st2.proved
    common = memo.keys() & memo2.keys()
    assert len(common) > 100
    assert all(memo[k] == memo2[k] for k in common)   # bit for bit, not approximately


def _problem_note(seed: int, held: bool) -> str:
    p = _problem(seed, held)
    exact(p, random.Random(0))
    return p.notes[-1]


def test_a_drift_in_the_vectorised_scores_is_caught(monkeypatch: pytest.MonkeyPatch
                                                   ) -> None:
    """A vectorised goodness one ulp off: every batch is dropped and counted, and the
    answer is the scalar path's."""
    want, _, _ = _solve(_problem(0))
    real = vector.goodness_vec

    def drift(*args: object, **kw: object) -> np.ndarray:
        out: np.ndarray = np.nextafter(real(*args, **kw), np.inf)  # type: ignore[arg-type]
        return out

    monkeypatch.setattr(exact_batch, "goodness_vec", drift)
    got, st, _ = _solve(_problem(0), monkeypatch)
    assert st.batch_mismatches > 0 and st.batched == 0
    assert got == want
