"""``exact``: a provably best assignment set for the CzM overall score (Eq. 4.32), by
branch and bound - beyond the thesis, which judged 3 agents x 14 goals out of reach.

Bound: the value of the partial set (each assignment scored with the agent's current
partial set) plus, for every goal still open, its best goodness for any agent given that
agent's partial set. It is admissible when goodness does not increase as an agent takes
more assignments (PMFs that add non-negative load, as in every shipped model; the CzM
check proves the sums' signs): adding assignments can then only lower scores.

Symmetry breaking: agents with identical values and identical partial sets are
interchangeable, and so are goals of one spec whose read keys are equal (only the first
order of their agents is tried). Scores are memoised by (agent, role, goal, partial set).
Reports nodes explored and the optimality gap (0 when the search finished).
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass

from gmodsctl.allocate.base import Problem, Proposal, agent_order
from gmodsctl.czm.scalar import AssignmentView, EvalError
from gmodsctl.model import expr as E

TIME_LIMIT_S = 60.0


@dataclass
class ExactStats:
    nodes: int = 0
    best: float = float("-inf")
    bound: float = float("inf")
    finished: bool = True

    @property
    def gap(self) -> float:
        if self.finished:
            return 0.0
        if self.best <= 0:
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


def exact(p: Problem, rng: random.Random, time_limit_s: float = TIME_LIMIT_S) -> list[Proposal]:
    order = agent_order(p, rng)
    rank = {a: i for i, a in enumerate(order)}
    roles = {g: p.roles_for(g) for g in p.goals}
    keys = read_keys(p)
    gsig = {g: (p.views[g].spec, tuple(sorted((k, v) for k, v in p.views[g].values.items()
                                              if k in keys))) for g in p.goals}
    memo: dict[tuple[str, str, str, tuple[str, ...]], float] = {}

    def value_of(a: str, r: str, g: str, extra: list[tuple[str, str]]) -> float:
        key = (a, r, g, tuple(sorted(f"{r2}:{g2}" for r2, g2 in extra)))
        if key not in memo:
            views = [AssignmentView(r2, p.views[g2]) for r2, g2 in extra]
            try:
                memo[key] = p.scorer.score(a, r, p.views[g], views).value
            except EvalError:
                memo[key] = 0.0
        return memo[key]

    counts = {g: sum(1 for a in order for r in roles[g] if value_of(a, r, g, []) > 0)
              for g in p.goals}
    goals = [g for g in p.goals if counts[g] > 0]
    goals.sort(key=lambda g: (counts[g], gsig[g], p.goals.index(g)))  # equal goals adjacent
    stats = ExactStats()
    deadline = time.perf_counter() + time_limit_s
    partial: dict[str, list[tuple[str, str]]] = {a: [] for a in order}
    contrib: dict[str, float] = {a: 0.0 for a in order}
    choice: list[tuple[str, str]] = []
    best_choice: list[tuple[str, str]] = []
    asig = {a: (tuple(sorted(p.scorer.ledgers[a].possesses.items())),
                tuple(sorted(p.scorer.ledgers[a].has.items())),
                len(p.scorer.ledgers[a].assignments)) for a in order}

    def agent_value(a: str) -> float:
        items = partial[a]
        return sum(value_of(a, r, g, items[:i] + items[i + 1:]) for i, (r, g) in enumerate(items))

    def bound(k: int) -> float:
        b = sum(contrib.values())
        for g in goals[k:]:
            b += max((value_of(a, r, g, partial[a]) for a in order for r in roles[g]),
                     default=0.0)
        return b

    def dfs(k: int) -> None:
        stats.nodes += 1
        if time.perf_counter() > deadline:
            stats.finished = False
            return
        if k == len(goals):
            v = sum(contrib.values())
            if v > stats.best + 1e-12:
                stats.best = v
                best_choice[:] = list(choice)
            return
        if bound(k) <= stats.best + 1e-12:
            return
        g = goals[k]
        floor = rank[choice[k - 1][0]] if k > 0 and gsig[goals[k - 1]] == gsig[g] else -1
        cands = []
        seen_sig = set()
        for a in order:
            if rank[a] < floor:
                continue
            sig = (asig[a], tuple(sorted(f"{r}:{gsig[x]}" for r, x in partial[a])))
            if sig in seen_sig:
                continue
            seen_sig.add(sig)
            for r in roles[g]:
                v = value_of(a, r, g, partial[a])
                if v > 0:
                    cands.append((v, a, r))
        cands.sort(key=lambda c: -c[0])
        for _, a, r in cands:
            old = contrib[a]
            partial[a].append((r, g))
            contrib[a] = agent_value(a)
            choice.append((a, r))
            dfs(k + 1)
            choice.pop()
            partial[a].pop()
            contrib[a] = old
            if not stats.finished:
                return

    dfs(0)
    if not stats.finished:
        stats.bound = bound(0)
    out = []
    for (a, r), g in zip(best_choice, goals, strict=False):
        out.append(Proposal(a, r, g, p.score(a, r, g)))
    for prop in out:
        p.scorer.add(prop.agent, prop.role, p.views[prop.goal])
    p.notes.append(f"exact: objective {stats.best:.6g}, {stats.nodes:,} nodes, gap "
                   f"{stats.gap:.3g}" + ("" if stats.finished else " (time limit)"))
    p.exact_stats = stats  # type: ignore[attr-defined]
    return out
