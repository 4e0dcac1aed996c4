"""Phase 3d: task allocation (chapter 4, appendix D). One interface: an algorithm takes
the unassigned active leaf goals, the agents and the current assignments (a
:class:`Problem`) and returns new assignments. All randomness comes from the seed."""

from __future__ import annotations

import random

from gmodsctl._dataclass import dataclass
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


@dataclass(frozen=True)
class AlgorithmInfo:
    """One allocation algorithm: everything about it is here, so adding one is one entry
    (ARCHITECTURE.md, recipes). ``why`` completes "chosen by NAME: ..." in ``allocate
    --explain``; ``experiments`` says whether ``gmodsctl experiment`` may run it (the CMS
    experiment's vectorised choices are bound to these functions by a test)."""

    name: str
    run: Algorithm
    why: str
    source: str
    experiments: bool = True


REGISTRY: tuple[AlgorithmInfo, ...] = (
    AlgorithmInfo("random", random_choice, "a random capable agent", "§4.4.2, D.2"),
    AlgorithmInfo("round-robin", round_robin, "the capable agent with the fewest assignments",
                  "§4.4.2, D.3"),
    AlgorithmInfo("greedy", greedy, "the highest goodness / (assignments + 1), Eq. 4.21",
                  "§4.4.2, D.4"),
    AlgorithmInfo("attributes-greedy", attributes_greedy, "the highest goodness",
                  "§4.4.2, D.4"),
    AlgorithmInfo("attributes-enhanced", attributes_enhanced,
                  "the highest marginal contribution, Eq. 4.20", "§4.4.2, D.5"),
    AlgorithmInfo("brute-force-omacs", brute_force_omacs, "part of the best set by Eq. 4.29",
                  "§4.5.2, Eqs. 4.28, 4.29"),
    AlgorithmInfo("brute-force-omacs-batch", brute_force_omacs_batch,
                  "part of the best new set by Eq. 4.29", "§4.5.2 (batch reading of Φ)"),
    AlgorithmInfo("brute-force-czm", brute_force_czm, "part of the best set by Eq. 4.32",
                  "§4.5.2, Eq. 4.32"),
    AlgorithmInfo("exact", exact, "part of a provably best set by Eq. 4.32",
                  "Eq. 4.32 (branch and bound / dynamic programme)"),
    AlgorithmInfo("lookahead", lookahead, "the first step of a plan that covers every goal",
                  "chapter 2 (capabilities agents gain)", experiments=False),
)
INFO: dict[str, AlgorithmInfo] = {a.name: a for a in REGISTRY}
ALGORITHMS: dict[str, Algorithm] = {a.name: a.run for a in REGISTRY}
"""Name -> function, derived from REGISTRY (the one place algorithms are listed)."""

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


__all__ = ["ALGORITHMS", "INFO", "POLICIES", "REGISTRY", "AlgorithmInfo", "Problem", "Proposal",
           "allocate", "policy"]
