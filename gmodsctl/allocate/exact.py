"""``exact``: a provably best assignment set for the CzM overall score (Eq. 4.32) - beyond
the thesis, which judged 3 agents x 14 goals out of reach. Three methods over one view of
the problem (:class:`~gmodsctl.allocate.exact_search.Search`: goal kinds, agent
signatures, Table 4.4's options, the pool; docs/allocation.md):

- columns (:mod:`~gmodsctl.allocate.exact_columns`) when some agents form a pool: the
  searched agents' pool-beating candidate sets, packed;
- the dynamic programme (:mod:`~gmodsctl.allocate.exact_dp`) when there is no pool;
- the branch and bound (:mod:`~gmodsctl.allocate.exact_search`) for everything else
  (policies, too many columns, a programme that does not apply).
"""

from __future__ import annotations

import random
from collections.abc import Callable

from gmodsctl.allocate import exact_columns, exact_dp
from gmodsctl.allocate.base import Problem, Proposal
from gmodsctl.allocate.exact_search import NODE_LIMIT, ExactStats, Search, read_keys

__all__ = ["METHODS", "NODE_LIMIT", "ExactStats", "Search", "exact", "read_keys"]

Method = Callable[[Search], list[tuple[str, str]] | None]
METHODS: dict[str, tuple[str, Method]] = {
    "columns": ("columns", exact_columns.solve),
    "dp": ("dynamic programme", exact_dp.solve),
    "search": ("branch and bound", lambda s: s.run()),
}
AUTO_SEARCH_NODES = 20_000
"""With a pool, ``auto`` first gives the branch and bound this many nodes: it is the fastest
method on small problems, and its choice among equal optima is the one every shipped
result was made with (docs/allocation.md). Only a search that finishes is kept."""


def _plan(s: Search, method: str, node_limit: int) -> list[tuple[str, int, bool]]:
    """(method, node limit, keep only if finished) to try in order."""
    if method == "auto":
        if s.pool_agents:
            return [("search", min(AUTO_SEARCH_NODES, node_limit), True),
                    ("columns", node_limit, False), ("search", node_limit, False)]
        return [("dp", node_limit, False), ("search", node_limit, False)]
    if method not in METHODS:
        raise ValueError(f"unknown exact method {method!r} (expected auto, "
                         f"{', '.join(METHODS)})")
    return [(method, node_limit, False)]


def exact(p: Problem, rng: random.Random, node_limit: int = NODE_LIMIT,
          use_pool: bool = True, method: str = "auto") -> list[Proposal]:
    """``method``: ``auto``, or ``columns``, ``dp`` or ``search`` to force one (the
    differential tests; a forced method that does not apply raises ValueError).
    ``use_pool=False`` branches over every agent (the pool and dominance off)."""
    s = Search(p, rng, node_limit, use_pool)
    best: list[tuple[str, str]] | None = None
    used, tried = "", []
    for name, limit, must_finish in _plan(s, method, node_limit):
        s.reset(limit)
        used, solve = METHODS[name]
        best = solve(s)
        if best is not None and must_finish and not s.stats.finished:
            tried.append(f"the {used} stopped at {limit:,} nodes")
            best = None
        if best is not None:
            break
    if best is None:
        raise ValueError(f"the {used} does not apply to this problem")
    stats = s.stats
    # each goal's goodness given what the agent held before: the memoised score of its
    # kind (equal to p.score, which would evaluate it again)
    out = [Proposal(a, r, g, s.value(a, s.item(r, s.kind[g]), ()))
           for (a, r), g in zip(best, s.goals, strict=False)]
    for prop in out:
        p.scorer.add(prop.agent, prop.role, p.views[prop.goal])
    why = "" if stats.finished else f" (node limit {node_limit:,})"
    if not stats.monotone:
        why += " (goodness rose with load: not proved optimal)"
    cols = f", {stats.columns:,} columns" if used == "columns" else ""
    after = f" ({'; '.join(tried)})" if tried else ""
    p.notes.append(f"exact ({used}){after}: objective {stats.best:.6g}, {stats.nodes:,} nodes"
                   f"{cols}, gap {stats.gap:.3g}, {stats.pool} pool agents" + why)
    p.exact_stats = stats  # type: ignore[attr-defined]
    return out
