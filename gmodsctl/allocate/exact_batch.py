"""Scores for ``exact`` in batches: many ``value(a, item, others)`` of one item at once by
the vectorised evaluator, written into the search's memo (issue 24, target 5).

The columns' enumeration asks, level by level, for each candidate set's members scored
with the rest of the set: thousands of scalar evaluations of one expression that differ
only in the PMF sums and the count of assignments. Each batch computes what the scalar
path would (:meth:`Search.value`, :meth:`Scorer.score`, Def. 4.12), to the last bit:

- the `sum` values start from the agent's running totals and add the others' terms one
  at a time in the others' order, as :meth:`Scorer.sums` does;
- Constraint 4.13's zero cases and a role without a goodness are left to the scalar path;
- an element whose value is not finite, or whose PMF is not, goes to the scalar path
  (which raises or gives 0.0 as it always does), and so does a whole batch the evaluator
  cannot do (a sum that reads the scored goal, ``count(a in assignments: ...)``);
- the first element of every batch is also scored by the scalar path; if the two differ
  in any bit the batch is dropped and counted (``ExactStats.batch_mismatches``: a test
  asserts it stays 0 on the benchmark's problems).

So the memo holds the same numbers either way; only the time differs.
"""

from __future__ import annotations

import numpy as np

from gmodsctl.allocate import exact_dp
from gmodsctl.allocate.exact_search import Search
from gmodsctl.czm.goodness import zero_case
from gmodsctl.czm.scalar import AssignmentView, EvalError
from gmodsctl.czm.vector import goodness_vec
from gmodsctl.model import Role
from gmodsctl.model import expr as E

MIN_BATCH = 8
"""Fewer missing scores than this for one item are left to the scalar path."""


def prefill(search: Search, a: str, pairs: list[tuple[int, tuple[int, ...]]]) -> None:
    """Score every (item, others) of agent ``a`` not yet in the memo, by item."""
    asig = search.asig[a]
    memo = search.memo
    todo: dict[int, dict[tuple[int, ...], None]] = {}
    for x, others in pairs:
        if (asig, x, others) not in memo:
            todo.setdefault(x, {})[others] = None
    for x, group in todo.items():
        if len(group) >= MIN_BATCH:
            _batch(search, asig, x, list(group))


def _closed(search: Search, role_name: str) -> list[E.Sum] | None:
    """The role's `sum` nodes when every one is cacheable (else None: scalar path)."""
    nodes, closed = exact_dp._sum_nodes(search, role_name)
    return nodes if closed else None


def _batch(search: Search, asig: int, x: int, group: list[tuple[int, ...]]) -> None:
    p, nk = search.p, len(search.rep)
    scorer, m = p.scorer, p.scorer.m
    agent = search.alone_agent[asig]
    led = scorer.ledgers[agent]
    role_name, kind = search.roles[x // nk], x % nk
    role = m.role_index[role_name]
    view = p.views[search.rep[kind]]
    if role.goodness is None or zero_case(m, role, view.spec, led.possesses, led.has):
        return
    nodes = _closed(search, role_name)
    if nodes is None:
        return
    agent_values = {**led.possesses, **led.has}
    current = scorer.sums(led, role, [])
    n = len(group)
    sums: dict[int, np.ndarray] = {}
    try:
        for node in nodes:
            total = np.full(n, current[id(node)], dtype=float)
            terms = [[_body(search, asig, node, agent_values, role, o) for o in others]
                     for others in group]
            width = max((len(t) for t in terms), default=0)
            for col in range(width):   # one term at a time, in the others' order
                add = np.array([t[col] if col < len(t) else 0.0 for t in terms])
                has = np.array([col < len(t) for t in terms])
                total = np.where(has, total + add, total)
            sums[id(node)] = total
        count = np.array([len(led.assignments) + len(o) for o in group], dtype=float)
        g = goodness_vec(m, role, agent_values, dict(view.values), view.spec, n, sums,
                         count, finite_pmfs=True)
    except EvalError:
        return
    if g.dtype == bool:
        return
    g = np.asarray(g, dtype=float)
    first = search.value_scalar(agent, x, group[0])
    if not np.isfinite(g[0]) or float(g[0]) != first:
        search.stats.batch_mismatches += int(np.isfinite(g[0]))
        return
    memo = search.memo
    for others, v in zip(group, g.tolist(), strict=True):
        if np.isfinite(v):
            memo[(asig, x, others)] = v
    search.stats.batched += int(np.isfinite(g).sum())


def _body(search: Search, asig: int, node: E.Sum, agent: dict[str, float], role: Role,
          o: int) -> float:
    """One other assignment's term of a `sum` node (:meth:`Scorer.body`), memoised per
    agent signature, node, scored role and other item."""
    nk = len(search.rep)
    key = (asig, id(node), role.name, o)
    v = search.batch_bodies.get(key)
    if v is None:
        held = AssignmentView(search.roles[o // nk], search.p.views[search.rep[o % nk]])
        v = search.p.scorer.body(node, agent, role, held)
        search.batch_bodies[key] = v
    return v
