"""``exact``'s shared view of a problem (:class:`Search`) and its branch and bound, the
method that applies to every problem (:mod:`gmodsctl.allocate.exact` chooses the method).

The search space is brute force's (every goal gets one of the agents whose goodness for
it, alone, is > 0; Table 4.4), searched goal by goal with (docs/allocation.md):

- **Kinds.** Goals of one spec whose read keys (the goal keys any goodness or PMF reads)
  are equal score alike; scores are memoised by (agent, role, kind, the agent's partial
  set of kinds), and consecutive goals of one kind take agents in non-decreasing order.
- **Agent symmetry.** Agents with equal capabilities, attributes and current assignments
  and equal partial sets are interchangeable: only the first is tried.
- **The pool.** An agent whose every score provably ignores its assignments (the
  interpreter is pure and never read them; :meth:`Scorer.constant_score`) contributes
  the same for a goal whatever else it holds, so the best pool agent per goal is known in
  closed form and is not branched over.
- **Dominance.** A searched agent takes a goal only if its goodness for it, given its
  partial set, beats the pool's: otherwise moving the goal to the pool loses nothing.
- **Bound.** The partial set's value plus, for every open goal, the best goodness any
  agent has for it now (or the pool's).
- **Ties.** Pool goals go to the least loaded of the equally good pool agents.

Dominance and bound are exact when goodness does not increase as an agent takes more
assignments (PMFs that add non-negative load, as in every shipped model). The search
checks this on every score it computes and, if it ever sees goodness rise, says the
result is not proved optimal (``ExactStats.monotone``). Reports nodes and the gap.
"""

from __future__ import annotations

import bisect
import random

from gmodsctl._dataclass import dataclass
from gmodsctl.allocate.base import Problem, agent_order
from gmodsctl.czm.scalar import AssignmentView, EvalError
from gmodsctl.model import expr as E

NODE_LIMIT = 2_000_000
"""Nodes before the search stops with the best set found and its gap: a count, not a
clock, so the same seed gives the same assignments on any machine."""
EPS = 1e-12


@dataclass
class ExactStats:
    nodes: int = 0
    best: float = float("-inf")
    bound: float = float("inf")
    finished: bool = True
    monotone: bool = True
    pool: int = 0        # agents handled in closed form
    columns: int = 0     # candidate sets (exact by columns)
    batched: int = 0     # scores computed in batches (exact_batch), the same numbers
    batch_mismatches: int = 0   # batches dropped: vectorised != scalar (expected 0)

    @property
    def proved(self) -> bool:
        return self.finished and self.monotone

    @property
    def gap(self) -> float:
        if self.proved:
            return 0.0
        if not self.monotone or self.best <= 0:
            return float("inf")
        return max(self.bound - self.best, 0.0) / self.best


def read_keys(p: Problem) -> set[str]:
    """Goal keys any goodness or PMF expression reads (others cannot change a score)."""
    m = p.scorer.m
    exprs = [r.goodness for r in m.roles if r.goodness is not None] + \
        [f.body for f in m.pmfs] + [g.when for r in m.roles for g in r.gains if g.when]
    keys: set[str] = set()
    for e in exprs:
        for node in E.walk(e):
            if isinstance(node, E.Ref) and "goal" in node.path:
                i = node.path.index("goal")
                if i + 1 < len(node.path):
                    keys.add(node.path[i + 1])
    return keys


class Search:
    """The problem as ``exact``'s methods see it: goal kinds, agent signatures, the options
    of Table 4.4, the pool, memoised scores; and the branch and bound itself."""

    def __init__(self, p: Problem, rng: random.Random, node_limit: int,
                 use_pool: bool = True) -> None:
        self.p = p
        self.order = agent_order(p, rng)
        self.rank = {a: i for i, a in enumerate(self.order)}
        self.stats = ExactStats()
        self.node_limit = node_limit
        self.keys = None if p.policy is not None else read_keys(p)
        self._kinds()
        self._agent_signatures()
        self.memo: dict[tuple[int, int, tuple[int, ...]], float] = {}
        self.fmemo: dict[tuple[int, tuple[int, ...]], float] = {}
        self.batch_bodies: dict[tuple[int, int, str, int], float] = {}
        self._options()
        self._pool(use_pool)
        self._goal_order()
        self.partial: dict[str, tuple[int, ...]] = {a: () for a in self.order}
        self.contrib: dict[str, float] = {a: 0.0 for a in self.order}
        self.pool_total = 0.0
        self.chosen: dict[str, list[str]] = {}
        self.choice: list[tuple[str, str]] = []
        self.best_choice: list[tuple[str, str]] = []

    def _sig(self, values: dict[str, str]) -> tuple[tuple[str, str], ...]:
        """The read keys' values: goals of one spec with equal signatures score alike."""
        return tuple(sorted((k, v) for k, v in values.items()
                            if self.keys is None or k in self.keys))

    def _kinds(self) -> None:
        p = self.p
        kind_of: dict[tuple[str, tuple[tuple[str, str], ...]], int] = {}
        self.kind: dict[str, int] = {}
        self.rep: list[str] = []
        for g in p.goals:
            s = (p.views[g].spec, self._sig(dict(p.views[g].values)))
            if s not in kind_of:
                kind_of[s] = len(self.rep)
                self.rep.append(g)
            self.kind[g] = kind_of[s]
        self.roles = sorted({r for g in p.goals for r in p.roles_for(g)})
        self.role_id = {r: i for i, r in enumerate(self.roles)}

    def _agent_signatures(self) -> None:
        """Agents with equal values and current assignments share memo entries."""
        asigs: dict[object, int] = {}
        self.asig: dict[str, int] = {}
        for a in self.order:
            led = self.p.scorer.ledgers[a]
            s2 = (tuple(sorted(led.possesses.items())), tuple(sorted(led.has.items())),
                  tuple(sorted((x.role, x.goal.spec, self._sig(dict(x.goal.values)))
                               for x in led.assignments)))
            self.asig[a] = asigs.setdefault(s2, len(asigs))
        self.alone_agent: dict[int, str] = {}
        for a in self.order:
            self.alone_agent.setdefault(self.asig[a], a)

    def _options(self) -> None:
        """Table 4.4: the (agent, role) pairs whose goodness for a kind, alone, is > 0."""
        self.options: list[list[tuple[str, str]]] = [[] for _ in self.rep]
        for k, g in enumerate(self.rep):
            for a in self.order:
                for r in self.p.roles_for(g):
                    if self.value(a, self.item(r, k), ()) > 0:
                        self.options[k].append((a, r))

    def _pool(self, use_pool: bool) -> None:
        """The agents whose every score ignores assignments, and the best of them per kind
        (ties: every pool agent as good as the best, for :meth:`spread`)."""
        p, nk = self.p, len(self.rep)
        pool: set[str] = set()
        if p.policy is None and use_pool:
            for a in self.order:
                mine = [(r, k) for k in range(nk) for (a2, r) in self.options[k] if a2 == a]
                if mine and all(p.scorer.constant_score(a, r, p.views[self.rep[k]]) is not None
                                for r, k in mine):
                    pool.add(a)
        self.stats.pool = len(pool)
        self.pool_agents = pool
        self.pool: list[tuple[float, str, str] | None] = []
        self.tied: list[list[tuple[str, str]]] = []
        for k in range(nk):
            best: tuple[float, str, str] | None = None
            for a, r in self.options[k]:
                if a in pool:
                    v = self.value(a, self.item(r, k), ())
                    if best is None or v > best[0] + EPS:
                        best = (v, a, r)
            self.pool.append(best)
            self.tied.append([(a, r) for a, r in self.options[k] if a in pool and best
                              and self.value(a, self.item(r, k), ()) >= best[0] - EPS])
        self.searched = [[(a, r, self.item(r, k)) for a, r in self.options[k] if a not in pool]
                         for k in range(nk)]
        self.pool0 = [pv[0] if pv is not None else 0.0 for pv in self.pool]

    def _goal_order(self) -> None:
        """Goals with fewer options first, kinds together; the open kinds after each
        position (for the bound)."""
        p = self.p
        self.goals = [g for g in p.goals if self.options[self.kind[g]]]
        self.goals.sort(key=lambda g: (len(self.options[self.kind[g]]), self.kind[g],
                                       p.goals.index(g)))
        self.rest: list[dict[int, int]] = []
        for i in range(len(self.goals) + 1):
            counts: dict[int, int] = {}
            for g in self.goals[i:]:
                counts[self.kind[g]] = counts.get(self.kind[g], 0) + 1
            self.rest.append(counts)

    def reset(self, node_limit: int) -> None:
        """Fresh statistics and incumbent for another method (the memo is kept)."""
        self.stats = ExactStats(pool=self.stats.pool)
        self.node_limit = node_limit
        self.best_choice = []

    def item(self, role: str, kind: int) -> int:
        return self.role_id[role] * len(self.rep) + kind

    def value(self, a: str, item: int, others: tuple[int, ...]) -> float:
        """goodness of ``item`` for agent ``a`` holding ``others`` besides its current
        assignments (Def. 4.1's relevant assignments)."""
        key = (self.asig[a], item, others)
        v = self.memo.get(key)
        if v is None:
            v = self.memo[key] = self.value_scalar(self.alone_agent[self.asig[a]], item,
                                                   others)
        return v

    def value_scalar(self, agent: str, item: int, others: tuple[int, ...]) -> float:
        """:meth:`value` by the scalar evaluator, not memoised (exact_batch checks its
        batches against it)."""
        nk = len(self.rep)
        role, kind = self.roles[item // nk], item % nk
        extra = [AssignmentView(self.roles[o // nk], self.p.views[self.rep[o % nk]])
                 for o in others]
        try:
            return self.p.scorer.score(agent, role, self.p.views[self.rep[kind]], extra).value
        except EvalError:
            return 0.0

    def agent_value(self, a: str, items: tuple[int, ...]) -> float:
        """Eq. 4.32 restricted to one agent: each item scored with the agent's others."""
        key = (self.asig[a], items)
        f = self.fmemo.get(key)
        if f is None:
            f = sum(self.value(a, x, items[:i] + items[i + 1:]) for i, x in enumerate(items))
            self.fmemo[key] = f
        return f

    def check_monotone(self, a: str, old: tuple[int, ...], new: tuple[int, ...]) -> None:
        """Goodness must not rise when the agent takes one more goal."""
        for i, x in enumerate(old):
            before = self.value(a, x, old[:i] + old[i + 1:])
            j = new.index(x)
            after = self.value(a, x, new[:j] + new[j + 1:])
            if after > before + 1e-9:
                self.stats.monotone = False

    def bound(self, i: int) -> float:
        b = sum(self.contrib.values()) + self.pool_total
        memo, asig, partial = self.memo, self.asig, self.partial
        for k, n in self.rest[i].items():
            best = self.pool0[k]
            for a, _, it in self.searched[k]:
                v = memo.get((asig[a], it, partial[a]))
                if v is None:
                    v = self.value(a, it, partial[a])
                if v > best:
                    best = v
            b += n * best
        return b

    def run(self) -> list[tuple[str, str]]:
        self.dfs(0)
        if not self.stats.finished:
            self.stats.bound = self.bound(0)
        if self.stats.best == float("-inf"):
            self.stats.best = 0.0
        return self.spread(self.best_choice)

    def spread(self, choice: list[tuple[str, str]]) -> list[tuple[str, str]]:
        """Pool goals among equally good pool agents go to the least loaded (then the
        first in the seeded order): the same objective, since their scores are constant."""
        load = {a: len(self.p.scorer.ledgers[a].assignments) for a in self.order}
        for a, _ in choice:
            if a not in self.pool_agents:
                load[a] += 1
        out = []
        for (a, r), g in zip(choice, self.goals, strict=False):
            if a in self.pool_agents:
                a, r = min(self.tied[self.kind[g]], key=lambda c: (load[c[0]], self.rank[c[0]]))
                load[a] += 1
            out.append((a, r))
        return out

    def dfs(self, i: int) -> None:
        st = self.stats
        st.nodes += 1
        if st.nodes > self.node_limit:
            st.finished = False
            return
        if i == len(self.goals):
            v = sum(self.contrib.values()) + self.pool_total
            if v > st.best + EPS:
                st.best = v
                self.best_choice = list(self.choice)
            return
        if self.bound(i) <= st.best + EPS:
            return
        g = self.goals[i]
        k = self.kind[g]
        n_agents = len(self.order)
        same = i > 0 and self.kind[self.goals[i - 1]] == k
        floor = self._rank(self.choice[i - 1]) if same else -1
        pv = self.pool[k]
        cands: list[tuple[float, int, str, str, tuple[int, ...], float]] = []
        seen: set[tuple[int, tuple[int, ...], str]] = set()
        for a, r, it in self.searched[k]:
            if self.rank[a] < floor:
                continue
            s = (self.asig[a], self.partial[a], r)
            if self.p.policy is None:
                if s in seen:
                    continue
            elif not self.p.policy(self.p, a, g, self.chosen):
                continue
            v = self.value(a, it, self.partial[a])
            if pv is not None and v <= pv[0] + EPS:
                continue  # dominated by the pool
            seen.add(s)
            items = list(self.partial[a])
            bisect.insort(items, it)
            new = tuple(items)
            f = self.agent_value(a, new)
            cands.append((f - self.contrib[a], self.rank[a], a, r, new, f))
        cands.sort(key=lambda c: (-c[0], c[1]))
        if pv is not None:
            # the pool as the last-ranked option
            pos = next((j for j, c in enumerate(cands) if c[0] < pv[0]), len(cands))
            cands.insert(pos, (pv[0], n_agents, pv[1], pv[2], (), 0.0))
        for _, rk, a, r, new, f in cands:
            if rk == n_agents:
                self.pool_total += pv[0] if pv is not None else 0.0
                self.choice.append((a, r))
                self.dfs(i + 1)
                self.choice.pop()
                self.pool_total -= pv[0] if pv is not None else 0.0
            else:
                old, oldc = self.partial[a], self.contrib[a]
                self.check_monotone(a, old, new)
                self.partial[a], self.contrib[a] = new, f
                self.chosen.setdefault(a, []).append(g)
                self.choice.append((a, r))
                self.dfs(i + 1)
                self.choice.pop()
                self.chosen[a].pop()
                self.partial[a], self.contrib[a] = old, oldc
            if not st.finished:
                return

    def _rank(self, choice: tuple[str, str]) -> int:
        """Option order for goals of one kind: searched agents by rank, the pool last."""
        a = choice[0]
        return len(self.order) if a in self.pool_agents else self.rank[a]
