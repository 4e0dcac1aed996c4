"""The allocation interface and the greedy family (§4.4.2, Eq. 4.21)."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from gmodsctl.czm.scalar import GoalView


@dataclass(frozen=True)
class Proposal:
    agent: str
    role: str
    goal: str        # instance id
    goodness: float


Score = Callable[[str, str, str, Sequence[tuple[str, str]]], float]
"""score(agent, role, goal, extra) -> goodness, where ``extra`` lists (role, goal) pairs
assigned to the agent in this allocation round, on top of its current assignments."""


@dataclass
class Problem:
    goals: list[str]                        # unassigned active leaves, in order
    views: dict[str, GoalView]
    agents: list[str]                       # in declaration order
    roles_for: Callable[[str], list[str]]   # roles that achieve a goal instance's spec
    load: dict[str, int]                    # current number of assignments per agent
    score: Score
    policy: Callable[[str, str], bool] | None = None  # (agent, goal) -> allowed?


Algorithm = Callable[[Problem, random.Random], list[Proposal]]


def agent_order(p: Problem, rng: random.Random) -> list[str]:
    """Ties are broken by a seeded permutation of the agents (documented)."""
    order = list(p.agents)
    rng.shuffle(order)
    return order


def _candidates(p: Problem, goal: str, order: list[str],
                extra: dict[str, list[tuple[str, str]]]) -> list[tuple[str, str, float]]:
    out = []
    for a in order:
        if p.policy is not None and not p.policy(a, goal):
            continue
        for r in p.roles_for(goal):
            g = p.score(a, r, goal, extra.get(a, []))
            if g > 0:
                out.append((a, r, g))
    return out


def _run(p: Problem, rng: random.Random,
         pick: Callable[[list[tuple[str, str, float]], dict[str, int]], tuple[str, str, float]]
         ) -> list[Proposal]:
    order = agent_order(p, rng)
    load = dict(p.load)
    extra: dict[str, list[tuple[str, str]]] = {}
    out: list[Proposal] = []
    for goal in p.goals:
        cands = _candidates(p, goal, order, extra)
        if not cands:
            continue
        a, r, g = pick(cands, load)
        out.append(Proposal(a, r, goal, g))
        load[a] = load.get(a, 0) + 1
        extra.setdefault(a, []).append((r, goal))
    return out


def greedy(p: Problem, rng: random.Random) -> list[Proposal]:
    """Eq. 4.21: goodness / number of the agent's assignments, counting the one being
    considered (n + 1; as printed it divides by zero for an idle agent)."""
    return _run(p, rng, lambda cs, load: max(cs, key=lambda c: c[2] / (load.get(c[0], 0) + 1)))


def round_robin(p: Problem, rng: random.Random) -> list[Proposal]:
    """§4.4.2: the capable agent with the fewest assignments."""
    return _run(p, rng, lambda cs, load: min(cs, key=lambda c: load.get(c[0], 0)))


def random_choice(p: Problem, rng: random.Random) -> list[Proposal]:
    """§4.4.2: a random capable agent (goodness > 0)."""
    return _run(p, rng, lambda cs, load: cs[rng.randrange(len(cs))])


def attributes_greedy(p: Problem, rng: random.Random) -> list[Proposal]:
    """§4.4.2: the agent with the highest goodness (attributes through PMFs)."""
    return _run(p, rng, lambda cs, load: max(cs, key=lambda c: c[2]))


ALGORITHMS: dict[str, Algorithm] = {
    "greedy": greedy,
    "round-robin": round_robin,
    "random": random_choice,
    "attributes-greedy": attributes_greedy,
}


def allocate(name: str, p: Problem, seed: int = 0) -> list[Proposal]:
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm '{name}' (choose from {', '.join(ALGORITHMS)})")
    return ALGORITHMS[name](p, random.Random(seed))
