"""``exact`` by columns: the optimum of Eq. 4.32 as a packing of candidate sets, for
problems with a pool (docs/allocation.md, "exact by columns").

When the pool's scores ignore load and goodness never rises with load, some optimum gives
each searched agent only goals it scores strictly better than the pool *given the rest of
its set* (move any other goal to the pool: the pool gains at least what the agent loses,
and the agent's remaining goals do not lose). So:

1. **Columns.** For each class of interchangeable searched agents, enumerate every
   multiset of goal kinds in which each member beats the pool (grown item by item; a set
   that fails is not extended, since under monotonicity its supersets fail too). A
   column's gain is the agent's value (Eq. 4.32 restricted to it) minus what the pool
   would score for the same goals.
2. **Packing.** Choose one column (or none) per agent so that no kind is used more often
   than it occurs, maximising the total gain: a branch and bound over agents, candidates
   in decreasing gain, interchangeable agents in non-decreasing candidate order, bounded by
   a Lagrangian relaxation of the kind capacities (multipliers from a subgradient method
   at the root; any non-negative multipliers give a valid bound).

The optimum is the pool's total plus the packing's gain. Monotonicity is checked on every
score computed, as in the branch and bound (``ExactStats.monotone``); the packing counts
nodes against the same node limit. Returns None (the caller falls back to the branch and
bound) when the method does not apply: a policy, no pool, a goal no pool agent can take, or
more than ``COLUMN_LIMIT`` columns.
"""

from __future__ import annotations

import numpy as np

from gmodsctl._dataclass import dataclass
from gmodsctl.allocate import exact_batch
from gmodsctl.allocate.exact_search import EPS, Search

COLUMN_LIMIT = 200_000
"""Candidate sets over all agent classes before the method gives way to the branch and
bound (a count: the same problem takes the same method on any machine)."""
SUBGRADIENT_STEPS = 300


@dataclass
class _Class:
    """Interchangeable searched agents (equal signatures) and their columns, best first."""
    agents: list[str]
    sets: list[tuple[int, ...]]
    gain: np.ndarray    # (columns,)
    usage: np.ndarray   # (columns, kinds): how often each column uses each kind


def solve(search: Search, column_limit: int = COLUMN_LIMIT) -> list[tuple[str, str]] | None:
    """The best choice per goal (in ``search.goals`` order), or None when the method does
    not apply."""
    p = search.p
    if p.policy is not None or not search.pool_agents or not search.goals:
        return None
    counts = np.zeros(len(search.rep), dtype=np.int64)
    for g in search.goals:
        counts[search.kind[g]] += 1
    if any(search.pool[k] is None for k in np.nonzero(counts)[0]):
        return None
    classes = _columns(search, counts, column_limit)
    if classes is None:
        return None
    search.stats.columns = sum(len(c.sets) for c in classes)
    packing = _Packing(search, classes, counts)
    picks = packing.run()
    pool_total = float(sum(search.pool0[search.kind[g]] for g in search.goals))
    search.stats.best = pool_total + packing.best
    if not search.stats.finished:
        search.stats.bound = pool_total + packing.root_bound
    return search.spread(_choice(search, classes, picks))


def _columns(search: Search, counts: np.ndarray, limit: int) -> list[_Class] | None:
    """Every pool-beating multiset of kinds per class of searched agents (step 1)."""
    nk = len(search.rep)
    by_sig: dict[int, list[str]] = {}
    for a in search.order:
        if a not in search.pool_agents:
            by_sig.setdefault(search.asig[a], []).append(a)
    classes: list[_Class] = []
    total = 0
    for agents in by_sig.values():
        a = agents[0]
        items = sorted({it for k in np.nonzero(counts)[0]
                        for (a2, _, it) in search.searched[int(k)] if a2 == a})
        found: list[tuple[float, tuple[int, ...]]] = []
        # by set size, each size's scores in batches (exact_batch); a set is extended only
        # by items that extended its parent (with an index >= its own last one): if
        # held + it' fails, every superset of it fails too under monotonicity
        level: list[tuple[tuple[int, ...], list[int]]] = [((), list(range(len(items))))]
        while level:
            cands: list[tuple[int, tuple[int, ...], int, tuple[int, ...]]] = []
            for parent, (held, allowed) in enumerate(level):
                for j in allowed:
                    it = items[j]
                    if sum(1 for x in held if x % nk == it % nk) >= counts[it % nk]:
                        continue
                    cands.append((parent, held, j, tuple(sorted(held + (it,)))))
            exact_batch.prefill(search, a, [(x, new[:i] + new[i + 1:])
                                            for _, _, _, new in cands
                                            for i, x in enumerate(new)])
            passed: list[list[tuple[int, tuple[int, ...]]]] = [[] for _ in level]
            for parent, held, j, new in cands:
                if held:
                    search.check_monotone(a, held, new)
                if not all(search.value(a, x, new[:i] + new[i + 1:]) >
                           search.pool0[x % nk] + EPS for i, x in enumerate(new)):
                    continue
                gain = search.agent_value(a, new) - sum(search.pool0[x % nk] for x in new)
                found.append((gain, new))
                total += 1
                if total > limit:
                    return None
                passed[parent].append((j, new))
            level = [(new, [j2 for j2, _ in kids if j2 >= j])
                     for kids in passed for j, new in kids]
        if not found:
            continue
        found.sort(key=lambda c: (-c[0], c[1]))
        usage = np.zeros((len(found), nk), dtype=np.int64)
        for row, (_, s) in enumerate(found):
            for x in s:
                usage[row, x % nk] += 1
        classes.append(_Class(agents, [s for _, s in found],
                              np.array([g for g, _ in found]), usage))
    return classes


class _Packing:
    """Step 2: one column or none per agent, kinds within their counts, best total gain."""

    def __init__(self, search: Search, classes: list[_Class], counts: np.ndarray) -> None:
        self.search = search
        self.classes = classes
        self.agent_class = [ci for ci, c in enumerate(classes) for _ in c.agents]
        self.cap = counts.copy()
        self.picks: list[int] = [-1] * len(self.agent_class)
        self.best = 0.0
        self.best_picks = [len(classes[ci].sets) for ci in self.agent_class]  # all empty
        self._greedy()
        self.lam = self._multipliers()
        self.reduced = [c.gain - c.usage @ self.lam for c in classes]
        # which columns no longer fit, kept up to date as columns are taken and given back:
        # per class the number of kinds each column needs more of than is left
        self.over = [np.asarray((c.usage > self.cap).sum(axis=1)) for c in classes]
        self.users: list[list[tuple[np.ndarray, np.ndarray]]] = []
        for c in classes:
            per_kind = []
            for k in range(len(self.cap)):
                cols = np.nonzero(c.usage[:, k] > 0)[0]
                per_kind.append((cols, c.usage[cols, k]))
            self.users.append(per_kind)
        self.root_bound = self.bound(0)

    def _take(self, usage: np.ndarray) -> None:
        for k in np.nonzero(usage)[0].tolist():
            old = int(self.cap[k])
            new = old - int(usage[k])
            for over, (cols, need) in zip(self.over, (u[k] for u in self.users),
                                          strict=True):
                over[cols[(need > new) & (need <= old)]] += 1
            self.cap[k] = new

    def _give_back(self, usage: np.ndarray) -> None:
        for k in np.nonzero(usage)[0].tolist():
            old = int(self.cap[k])
            new = old + int(usage[k])
            for over, (cols, need) in zip(self.over, (u[k] for u in self.users),
                                          strict=True):
                over[cols[(need > old) & (need <= new)]] -= 1
            self.cap[k] = new

    def _remaining(self, i: int) -> list[int]:
        """Agents per class from agent ``i`` on."""
        left = [0] * len(self.classes)
        for ci in self.agent_class[i:]:
            left[ci] += 1
        return left

    def _greedy(self) -> None:
        """An incumbent: each agent in turn takes its best column that still fits."""
        cap = self.cap.copy()
        value, picks = 0.0, []
        for ci in self.agent_class:
            c = self.classes[ci]
            fits = np.nonzero((c.usage <= cap).all(axis=1))[0]
            j = int(fits[0]) if len(fits) else len(c.sets)
            if len(fits):
                cap -= c.usage[j]
                value += float(c.gain[j])
            picks.append(j)
        self.best, self.best_picks = value, picks

    def _lagrangian(self, lam: np.ndarray, cap: np.ndarray, left: list[int]
                    ) -> tuple[float, np.ndarray]:
        """L(λ) = λ·cap + Σ agents max(0, max over fitting columns of gain - λ·usage), and
        the kinds the maximisers use (the subgradient is cap minus that)."""
        value = float(lam @ cap)
        used = np.zeros_like(cap)
        for ci, n in enumerate(left):
            if n == 0:
                continue
            c = self.classes[ci]
            fits = (c.usage <= cap).all(axis=1)
            if not fits.any():
                continue
            reduced = np.where(fits, c.gain - c.usage @ lam, -np.inf)
            j = int(np.argmax(reduced))
            if reduced[j] > 0:
                value += n * float(reduced[j])
                used += n * c.usage[j]
        return value, used

    def _multipliers(self) -> np.ndarray:
        """Subgradient descent on L(λ) from λ = 0, Polyak steps towards the incumbent;
        the multipliers of the lowest bound seen (deterministic: a fixed step count)."""
        left = self._remaining(0)
        lam = np.zeros(len(self.cap))
        best_value, best_lam = float("inf"), lam
        theta = 2.0
        stale = 0
        for _ in range(SUBGRADIENT_STEPS):
            value, used = self._lagrangian(lam, self.cap, left)
            if value < best_value - 1e-12:
                best_value, best_lam, stale = value, lam.copy(), 0
            else:
                stale += 1
                if stale >= 10:
                    theta, stale = theta / 2, 0
            g = (self.cap - used).astype(float)
            norm = float(g @ g)
            if norm == 0 or value - self.best <= EPS:
                break
            lam = np.maximum(0.0, lam - theta * (value - self.best) / norm * g)
        return best_lam

    def bound(self, i: int) -> float:
        """An upper bound on the gain agents ``i`` on can still add: L(λ) at the root
        multipliers over the columns that still fit."""
        return self._node(i)[0]

    def _node(self, i: int) -> tuple[float, float, np.ndarray]:
        """L(λ) for agents ``i`` on, a share of agent ``i``'s class that fixing agent ``i``
        to a column may be charged against, and which of that class's columns fit.

        A class's ``n`` remaining agents add at most the ``n`` largest reduced gains among
        the columns that fit, a column counted at most as often as the capacities let it
        be taken (interchangeable agents cannot all take the one best column when it
        holds a goal of which there is one). The share is the ``n``-th of those values:
        with agent ``i`` on column ``j`` the others add at most the sum less it, so the
        bound falls by at least that share less ``j``'s reduced gain."""
        left = self._remaining(i)
        value = float(self.lam @ self.cap)
        own = 0.0
        own_fits: np.ndarray = np.zeros(0, dtype=np.bool_)
        for ci, n in enumerate(left):
            if n == 0:
                continue
            c = self.classes[ci]
            fits = self.over[ci] == 0
            total, nth = self._top(c, self.reduced[ci], fits, n)
            value += total
            if ci == self.agent_class[i]:
                own, own_fits = nth, fits
        return value, own, own_fits

    def _top(self, c: _Class, red: np.ndarray, fits: np.ndarray, n: int
             ) -> tuple[float, float]:
        """The sum of the ``n`` largest positive reduced gains among fitting columns, each
        column at most as often as the capacities allow (zeros fill up), and the ``n``-th."""
        cand = np.nonzero(fits & (red > 0))[0]
        if len(cand) == 0:
            return 0.0, 0.0
        if len(cand) > n:
            cand = cand[np.argpartition(-red[cand], n - 1)[:n]]
        cand = cand[np.argsort(-red[cand], kind="stable")]
        if n == 1:
            v = float(red[cand[0]])
            return v, v
        use = c.usage[cand]
        with np.errstate(divide="ignore"):
            times = np.where(use > 0, self.cap[None, :] // np.maximum(use, 1),
                             n).min(axis=1)
        vals: list[float] = []
        for j, k in zip(cand.tolist(), times.tolist(), strict=True):
            vals.extend([float(red[j])] * int(min(k, n - len(vals))))
            if len(vals) >= n:
                break
        nth = vals[n - 1] if len(vals) >= n else 0.0
        return float(sum(vals)), nth

    def run(self) -> list[int]:
        self._dfs(0, 0.0, 0)
        return self.best_picks

    def _dfs(self, i: int, value: float, floor: int) -> None:
        """Agent ``i`` takes a column (or none). A column is tried only if the bound with
        agent ``i`` fixed to it - L(λ) less the column's reduced-cost shortfall against
        the class's best - can still beat the incumbent (reduced-cost fixing)."""
        st = self.search.stats
        st.nodes += 1
        if st.nodes > self.search.node_limit:
            st.finished = False
            return
        if i == len(self.agent_class):
            if value > self.best + EPS:
                self.best, self.best_picks = value, list(self.picks)
            return
        bound, own, fits = self._node(i)
        if value + bound <= self.best + EPS:
            return
        ci = self.agent_class[i]
        c, red = self.classes[ci], self.reduced[ci]
        same_next = i + 1 < len(self.agent_class) and self.agent_class[i + 1] == ci
        # the columns whose fixed bound can beat the incumbent now (it only rises in the
        # loop, so the test below, repeated per column, drops no column this keeps)
        keep = fits & (value + bound - (own - red) > self.best + EPS)
        keep[:floor] = False
        for j in np.nonzero(keep)[0].tolist() + [len(c.sets)]:
            shortfall = own - (float(red[j]) if j < len(c.sets) else 0.0)
            if value + bound - shortfall <= self.best + EPS:
                continue
            if j < len(c.sets):
                self._take(c.usage[j])
                self.picks[i] = j
                self._dfs(i + 1, value + float(c.gain[j]), j if same_next else 0)
                self._give_back(c.usage[j])
            else:
                self.picks[i] = j   # no column: everything to the pool
                self._dfs(i + 1, value, j if same_next else 0)
            if not st.finished:
                return


def _choice(search: Search, classes: list[_Class], picks: list[int]) -> list[tuple[str, str]]:
    """(agent, role) per goal in ``search.goals`` order, in the branch and bound's canonical
    form among equals (its agent symmetry and kind order; the objective is the same):

    - within a class, the picked columns go to the agents in the seeded order, the column
      whose goals come first in the goal order first (columns compared as sorted lists of
      their kinds' positions), agents without a column last;
    - within a kind, its goals in order go to the takers by rank, the pool last (spread
      among equally good pool agents by the caller)."""
    nk = len(search.rep)
    first: dict[int, int] = {}
    for pos, g in enumerate(search.goals):
        first.setdefault(search.kind[g], pos)
    takers: dict[int, list[tuple[int, str, str]]] = {}
    at = 0
    for c in classes:
        chosen = [c.sets[j] for j in picks[at:at + len(c.agents)] if j < len(c.sets)]
        at += len(c.agents)
        chosen.sort(key=lambda s: sorted((first[x % nk], x) for x in s))
        for a, s in zip(sorted(c.agents, key=search.rank.__getitem__), chosen, strict=False):
            for x in s:
                takers.setdefault(x % nk, []).append((search.rank[a], a, search.roles[x // nk]))
    out: list[tuple[str, str]] = []
    queue = {k: sorted(v) for k, v in takers.items()}
    for g in search.goals:
        k = search.kind[g]
        if queue.get(k):
            _, a, r = queue[k].pop(0)
            out.append((a, r))
        else:
            pv = search.pool[k]
            assert pv is not None
            out.append((pv[1], pv[2]))
    return out
