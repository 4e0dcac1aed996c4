"""``exact`` by dynamic programming over agents and multisets of goal kinds: the optimum
of Eq. 4.32 with no assumption on how goodness changes with load.

Eq. 4.32 is a sum over agents of each agent's value for the multiset of goal kinds it gets
(goals of one spec with equal read keys score alike), so

    V_i(s) = max over x <= s of  F_i(x) + V_{i+1}(s - x),    V_last(s) = F_last(s)

over the remaining multiset s, agents in the seeded order. F_i is computed for every
multiset at once by the vectorised evaluator (:func:`goodness_vec`): the agent's PMF sums
are its current sums plus x times each kind's `sum` body. It applies when every `sum` is
closed (reads only the bound assignment, the agent and the role), each agent has at most
one role per kind, there is no policy, and the lattice is small (``MAX_TRANSITIONS``);
otherwise :mod:`gmodsctl.allocate.exact` searches. Before it is used, F is checked against
the scalar evaluator on every agent's singletons and, once per call, the whole multiset.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from gmodsctl._dataclass import dataclass
from gmodsctl.allocate.exact_search import Search
from gmodsctl.czm.scalar import AssignmentView, EvalError
from gmodsctl.czm.scoring import cacheable_sums
from gmodsctl.czm.vector import goodness_vec
from gmodsctl.model import Model
from gmodsctl.model import expr as E

MAX_TRANSITIONS = 3_000_000


_SUM_NODES: dict[tuple[int, str], tuple[object, tuple[list[E.Sum], bool]]] = {}
"""(id of the model, role) -> (the model, kept alive; the answer): models are immutable."""


def _sum_nodes(search: Search, role_name: str) -> tuple[list[E.Sum], bool]:
    """The role's `sum` nodes, and whether all of them are closed (cacheable)."""
    m = search.p.scorer.m
    got = _SUM_NODES.get((id(m), role_name))
    if got is not None and got[0] is m:
        return got[1]
    out = _role_sum_nodes(m, role_name)
    _SUM_NODES[(id(m), role_name)] = (m, out)
    return out


def _role_sum_nodes(m: Model, role_name: str) -> tuple[list[E.Sum], bool]:
    role = m.role_index[role_name]
    exprs = [role.goodness] if role.goodness is not None else []
    todo, seen = list(role.uses), set()
    while todo:
        name = todo.pop()
        if name in seen or name not in m.pmf_index:
            continue
        seen.add(name)
        exprs.append(m.pmf_index[name].body)
        todo.extend(m.pmf_index[name].utilizes)
    every = [n for e in exprs for n in E.walk(e) if isinstance(n, E.Sum)]
    closed = [n for e in exprs for n in cacheable_sums(e)]
    return closed, len(closed) == len(every)


def solve(search: Search) -> list[tuple[str, str]] | None:
    """The best choice per goal (in ``search.goals`` order), or None when the programme
    does not apply."""
    if search.p.policy is not None or not search.goals:
        return None
    lattice = _Lattice.build(search)
    if lattice is None:
        return None
    F: dict[int, np.ndarray] = {}
    whole = [True]   # the whole-set check is still to be made in this call
    for a in lattice.agents:
        sig = search.asig[a]
        if sig not in F:
            f = _agent_values(search, a, lattice.kinds, lattice.role_of, lattice.X, whole)
            if f is None:
                return None
            F[sig] = f
    V, arg = lattice.backward(search, [F[search.asig[a]] for a in lattice.agents])
    top = V[0][-1]
    if not np.isfinite(top):
        return None
    search.stats.best = float(top)
    return lattice.reconstruct(search, arg)


@dataclass
class _Lattice:
    """The multisets x <= counts of the problem's kinds, in mixed radix: state j is
    Σ_k x_k w_k; the agents that can take some kind, and each one's role per kind."""

    kinds: list[int]
    counts: list[int]
    agents: list[str]
    role_of: dict[tuple[str, int], str]
    X: np.ndarray
    weights: list[int]
    cache: dict[int, np.ndarray]

    @staticmethod
    def build(search: Search) -> _Lattice | None:
        """None when the lattice is too large or an agent has two roles for one kind
        (the multiset would not say which)."""
        kinds = sorted({search.kind[g] for g in search.goals})
        counts = [sum(1 for g in search.goals if search.kind[g] == k) for k in kinds]
        if math.prod((c + 1) * (c + 2) // 2 for c in counts) > MAX_TRANSITIONS:
            return None
        agents = [a for a in search.order if any(a == x for k in kinds
                                                 for x, _ in search.options[k])]
        role_of: dict[tuple[str, int], str] = {}
        for k in kinds:
            for a, r in search.options[k]:
                if (a, k) in role_of:
                    return None
                role_of[(a, k)] = r
        K = len(kinds)
        X = np.array(list(itertools.product(*[range(c + 1) for c in counts])),
                     dtype=np.int64).reshape(-1, K)
        weights = [math.prod(c + 1 for c in counts[j + 1:]) for j in range(K)]
        return _Lattice(kinds, counts, agents, role_of, X, weights, {})

    def above(self, j: int) -> np.ndarray:
        """The states s >= X[j]: j plus every y <= counts - X[j] (computed once)."""
        if j in self.cache:
            return self.cache[j]
        out = np.array([j], dtype=np.int64)
        for col in range(len(self.kinds)):
            steps = np.arange(self.counts[col] - self.X[j, col] + 1,
                              dtype=np.int64) * self.weights[col]
            out = np.add.outer(out, steps).ravel()
        self.cache[j] = out
        return out

    def backward(self, search: Search, F: list[np.ndarray]
                 ) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """V_i(s) = max over x <= s of F_i(x) + V_{i+1}(s - x), from the last agent back,
        and the maximising x per state (nodes: the transitions evaluated)."""
        n = len(F)
        V = [np.empty(0)] * n
        arg = [np.zeros(0, dtype=np.int64)] * n
        V[-1] = F[-1].copy()
        search.stats.nodes = 0
        for i in range(n - 2, -1, -1):
            f, nxt = F[i], V[i + 1]
            best = np.full(len(self.X), -np.inf)
            choice = np.zeros(len(self.X), dtype=np.int64)
            for jj in np.nonzero(np.isfinite(f))[0]:
                j = int(jj)
                s = self.above(j)
                cand = f[j] + nxt[s - j]
                better = cand > best[s] + 1e-12
                best[s[better]] = cand[better]
                choice[s[better]] = j
                search.stats.nodes += len(s)
            V[i], arg[i] = best, choice
        return V, arg

    def reconstruct(self, search: Search, arg: list[np.ndarray]) -> list[tuple[str, str]]:
        """Which multiset each agent takes, then goals of each kind in order to them."""
        state = len(self.X) - 1
        taken: dict[str, np.ndarray] = {}
        for i, a in enumerate(self.agents):
            pick = int(arg[i][state]) if i < len(self.agents) - 1 else state
            taken[a] = self.X[pick]
            state -= pick
        pools = {k: [g for g in search.goals if search.kind[g] == k] for k in self.kinds}
        given: dict[str, tuple[str, str]] = {}
        for a in self.agents:
            for col, k in enumerate(self.kinds):
                for _ in range(int(taken[a][col])):
                    given[pools[k].pop(0)] = (a, self.role_of[(a, k)])
        return [given[g] for g in search.goals]


def _agent_values(search: Search, a: str, kinds: list[int],
                  role_of: dict[tuple[str, int], str], X: np.ndarray,
                  whole: list[bool]) -> np.ndarray | None:
    """F_a(x) for every multiset x: Σ_k x_k goodness(kind k | the others in x), -inf where
    x holds a kind the agent cannot take."""
    p, scorer = search.p, search.p.scorer
    m = scorer.m
    led = scorer.ledgers[a]
    agent_values = {**led.possesses, **led.has}
    n_states = len(X)
    f = np.zeros(n_states)
    for col, k in enumerate(kinds):
        if (a, k) not in role_of:
            f[X[:, col] > 0] = -np.inf
    base_count = len(led.assignments)
    currents: dict[str, dict[int, float]] = {}
    bodies: dict[tuple[int, str], np.ndarray] = {}
    for col, k in enumerate(kinds):
        if (a, k) not in role_of:
            continue
        rows = np.nonzero((X[:, col] > 0) & np.isfinite(f))[0]
        if len(rows) == 0:
            continue
        role_name = role_of[(a, k)]
        role = m.role_index[role_name]
        if role.goodness is None:
            f[rows] += X[rows, col] * search.value(a, search.item(role_name, k), ())
            continue
        nodes, closed = _sum_nodes(search, role_name)
        if not closed:
            return None
        if role_name not in currents:
            currents[role_name] = scorer.sums(led, role, [])
        current = currents[role_name]
        sums = {}
        for node in nodes:
            # each kind's `sum` body, once per (node, role): it does not depend on the
            # kind being scored
            per_kind = bodies.get((id(node), role_name))
            if per_kind is None:
                per_kind = np.zeros(len(kinds))
                for c2, k2 in enumerate(kinds):
                    if (a, k2) in role_of:
                        held = AssignmentView(role_of[(a, k2)], p.views[search.rep[k2]])
                        try:
                            per_kind[c2] = scorer.body(node, agent_values, role, held)
                        except EvalError:
                            return None
                bodies[(id(node), role_name)] = per_kind
            others = X[rows].astype(float)
            others[:, col] -= 1
            sums[id(node)] = current[id(node)] + others @ per_kind
        view = p.views[search.rep[k]]
        try:
            g = goodness_vec(m, role, agent_values, dict(view.values), view.spec, len(rows),
                             sums, base_count + X[rows].sum(axis=1) - 1)
        except EvalError:
            return None
        if g.dtype == bool:
            return None
        f[rows] += X[rows, col] * np.nan_to_num(g, nan=0.0)
    if not _agrees(search, a, kinds, role_of, X, f, whole):
        return None
    return f


def _agrees(search: Search, a: str, kinds: list[int], role_of: dict[tuple[str, int], str],
            X: np.ndarray, f: np.ndarray, whole: list[bool]) -> bool:
    """The vectorised F against the scalar evaluator: on every agent's singletons (their
    scalar scores are memoised already), and on the whole multiset - every kind, each
    as often as it occurs, scored with all the others - for the first agent of the call
    that can take it (``whole[0]`` until then). The whole set is the costly check (its
    scalar scores sum over every other item) and exercises the same vectorised code for
    every agent; it stays once per call, so every call is bound to the scalar evaluator
    under load."""
    checks = [j for j in range(len(X)) if X[j].sum() == 1]
    if whole[0] and np.isfinite(f[len(X) - 1]):
        checks.append(len(X) - 1)
        whole[0] = False
    for j in checks:
        if not np.isfinite(f[j]):
            continue
        items = tuple(sorted(search.item(role_of[(a, k)], k)
                             for col, k in enumerate(kinds) for _ in range(int(X[j, col]))))
        if abs(search.agent_value(a, items) - f[j]) > 1e-9:
            return False
    return True
