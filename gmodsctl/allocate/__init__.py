"""Phase 3d: task allocation (chapter 4, appendix D). One interface: an algorithm takes
the unassigned active leaf goals, the agents and the current assignments (a
:class:`Problem`) and returns new assignments. All randomness comes from the seed."""

from __future__ import annotations

import random

from gmodsctl.allocate.base import (
    Algorithm,
    Policy,
    Problem,
    Proposal,
    attributes_enhanced,
    attributes_greedy,
    distinct_by,
    greedy,
    one_task_per_agent,
    random_choice,
    round_robin,
)
from gmodsctl.allocate.brute import brute_force_czm, brute_force_omacs, brute_force_omacs_batch
from gmodsctl.allocate.exact import exact
from gmodsctl.allocate.lookahead import lookahead

ALGORITHMS: dict[str, Algorithm] = {
    "random": random_choice,
    "round-robin": round_robin,
    "greedy": greedy,
    "attributes-greedy": attributes_greedy,
    "attributes-enhanced": attributes_enhanced,
    "brute-force-omacs": brute_force_omacs,
    "brute-force-omacs-batch": brute_force_omacs_batch,
    "brute-force-czm": brute_force_czm,
    "exact": exact,
    "lookahead": lookahead,
}

POLICIES: dict[str, Policy] = {"one-task-per-agent": one_task_per_agent}


def policy(name: str) -> Policy:
    """A named policy: ``one-task-per-agent`` or ``distinct-by:KEY``."""
    if name.startswith("distinct-by:"):
        return distinct_by(name.removeprefix("distinct-by:"))
    if name not in POLICIES:
        raise ValueError(f"unknown policy '{name}' (one-task-per-agent, distinct-by:KEY)")
    return POLICIES[name]


def allocate(name: str, p: Problem, seed: int = 0) -> list[Proposal]:
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm '{name}' (choose from {', '.join(ALGORITHMS)})")
    return ALGORITHMS[name](p, random.Random(seed))


__all__ = ["ALGORITHMS", "POLICIES", "Problem", "Proposal", "allocate", "policy"]
