"""The allocation interface (appendix D) and the greedy family of §4.4.2.

An algorithm takes a :class:`Problem` - the unassigned active leaf goals, the agents, a
:class:`~gmodsctl.czm.scoring.Scorer` holding the current assignments - and a seeded
random generator, and returns new assignments (:class:`Proposal`). Ties are broken by a
seeded permutation of the agents (``agent_order``).
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.czm.scalar import AssignmentView, EvalError, GoalView
from gmodsctl.czm.scoring import Scorer


@dataclass(frozen=True)
class Proposal:
    agent: str
    role: str
    goal: str        # instance id
    goodness: float


Policy = Callable[["Problem", str, str, dict[str, list[str]]], bool]
"""policy(problem, agent, goal, chosen so far: agent -> goals) -> allowed? Problem-specific
rules (``one-task-per-agent``, ``distinct-by:KEY``), plugged in without editing an
algorithm."""


@dataclass
class Problem:
    goals: list[str]
    views: dict[str, GoalView]
    agents: list[str]
    roles_for: Callable[[str], list[str]]
    scorer: Scorer
    policy: Policy | None = None
    secondary_spec: str | None = None   # the "relay" goals of Eq. 4.29
    notes: list[str] = field(default_factory=list)
    plan: list[dict[str, object]] = field(default_factory=list)
    """A planning algorithm's whole plan as data (lookahead): goal, agent, role,
    goodness, and whether the step is made now or needs what earlier steps give."""

    def score(self, agent: str, role: str, goal: str,
              extra: list[AssignmentView] | None = None) -> float:
        try:
            return self.scorer.score(agent, role, self.views[goal], extra).value
        except EvalError:
            return 0.0

    def load(self, agent: str) -> int:
        return len(self.scorer.ledgers[agent].assignments)


Algorithm = Callable[[Problem, random.Random], list[Proposal]]


def agent_order(p: Problem, rng: random.Random) -> list[str]:
    order = list(p.agents)
    rng.shuffle(order)
    return order


def candidates(p: Problem, goal: str, order: list[str], chosen: dict[str, list[str]]
               ) -> list[tuple[str, str, float]]:
    """(agent, role, goodness) with goodness > 0 (a valid assignment, §5.3.1)."""
    out = []
    for a in order:
        if p.policy is not None and not p.policy(p, a, goal, chosen):
            continue
        for r in p.roles_for(goal):
            g = p.score(a, r, goal)
            if g > 0:
                out.append((a, r, g))
    return out


Pick = Callable[[Problem, str, list[tuple[str, str, float]]], tuple[str, str, float]]


def sequential(p: Problem, rng: random.Random, pick: Pick) -> list[Proposal]:
    """Goals in order; for each, the candidate ``pick`` prefers; the scorer records it."""
    order = agent_order(p, rng)
    chosen: dict[str, list[str]] = {}
    out: list[Proposal] = []
    for goal in p.goals:
        cands = candidates(p, goal, order, chosen)
        if not cands:
            continue
        a, r, g = pick(p, goal, cands)
        out.append(Proposal(a, r, goal, g))
        p.scorer.add(a, r, p.views[goal])
        chosen.setdefault(a, []).append(goal)
    return out


TIE = 1e-9
"""Scores within this of the best are equal (0.6 / 3 and 0.8 / 4 are both 0.2, though
not in floating point): the first such candidate in the seeded agent order wins. The CMS
experiment's vectorised choices use the same rule (experiments/cms.py)."""

C = tuple[str, str, float]


def best_by(cs: list[C], value: Callable[[C], float]) -> C:
    """The first candidate (in agent order) whose value is within ``TIE`` of the best."""
    values = [value(c) for c in cs]
    top = max(values)
    return next(c for c, v in zip(cs, values, strict=True) if v >= top - TIE)


def greedy(p: Problem, rng: random.Random) -> list[Proposal]:
    """Eq. 4.21: goodness / the agent's number of assignments, counting the one being
    considered (n + 1): as printed it divides by zero for an idle agent."""
    return sequential(p, rng, lambda p_, g, cs: best_by(cs, lambda c: c[2] / (p_.load(c[0]) + 1)))


def round_robin(p: Problem, rng: random.Random) -> list[Proposal]:
    """§4.4.2: the capable agent (goodness > 0) with the fewest assignments."""
    return sequential(p, rng, lambda p_, g, cs: min(cs, key=lambda c: p_.load(c[0])))


def random_choice(p: Problem, rng: random.Random) -> list[Proposal]:
    """§4.4.2: a random capable agent."""
    return sequential(p, rng, lambda p_, g, cs: cs[rng.randrange(len(cs))])


def attributes_greedy(p: Problem, rng: random.Random) -> list[Proposal]:
    """§4.4.2: the agent with the highest goodness (attributes through the PMFs)."""
    return sequential(p, rng, lambda p_, g, cs: best_by(cs, lambda c: c[2]))


def attributes_enhanced(p: Problem, rng: random.Random) -> list[Proposal]:
    """§4.4.2, Eq. 4.20 read as the marginal contribution of the agent with n current
    assignments: Δ = goodness_new · (n + 1) - goodness_old · n, where goodness_old is the
    goodness of its current assignments (the quality each of its n reviews has now). As
    printed, Eq. 4.20 subtracts the previous Δ instead (docs/errata.md)."""
    def delta(p_: Problem, goal: str, c: tuple[str, str, float]) -> float:
        a, r, g_new = c
        ledger = p_.scorer.ledgers[a]
        n = len(ledger.assignments)
        if n == 0:
            return g_new
        last = ledger.assignments[-1]
        try:
            g_old = p_.scorer.score(a, last.role, last.goal, exclude=last.goal).value
        except EvalError:
            g_old = 0.0
        return g_new * (n + 1) - g_old * n

    return sequential(p, rng, lambda p_, g, cs: best_by(cs, lambda c: delta(p_, g, c)))


def one_task_per_agent(p: Problem, agent: str, goal: str,
                       chosen: dict[str, list[str]]) -> bool:
    """A policy: no agent gets more than one goal in one allocation round."""
    return not chosen.get(agent)


def distinct_by(key: str) -> Policy:
    """A policy: an agent never holds two goals with the same value of ``key`` (the CMS's
    three *distinct* reviewers per paper), counting its current assignments too."""
    def policy(p: Problem, agent: str, goal: str, chosen: dict[str, list[str]]) -> bool:
        v = p.views[goal].values.get(key)
        if v is None:
            return True
        held = [a.goal.values.get(key) for a in p.scorer.ledgers[agent].assignments]
        held += [p.views[g].values.get(key) for g in chosen.get(agent, [])]
        return v not in held
    return policy
