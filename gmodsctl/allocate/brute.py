"""The brute-force allocators of §4.5.2 (Table 4.4): every combination of capable agents
for the unassigned goals, scored as a whole.

- ``brute-force-omacs``: Eqs. 4.28, 4.29 - rcf scores, divided among an agent's tasks,
  minus a penalty for concentrating the relay (secondary) tasks;
- ``brute-force-czm``: Eq. 4.32 - the sum of goodness over the set, each assignment scored
  with the agent's other assignments in the set (Def. 4.1's relevant assignments). Eq.
  4.30's "+ distance" is the same for every set that assigns every goal, so it does not
  change the choice and is left out.

Both respect the problem's policy: combinations that break it are skipped.
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Sequence

from gmodsctl.allocate.base import Problem, Proposal, agent_order
from gmodsctl.czm.goodness import rcf
from gmodsctl.czm.scalar import AssignmentView, EvalError

MAX_COMBINATIONS = 2_000_000


def _table(p: Problem, order: list[str]) -> list[list[tuple[str, str]]]:
    """Table 4.4: for each goal, the (agent, role) pairs that can achieve it."""
    out = []
    for goal in p.goals:
        opts = []
        for a in order:
            for r in p.roles_for(goal):
                if p.score(a, r, goal) > 0:
                    opts.append((a, r))
                    break
        out.append(opts)
    return out


def czm_objective(p: Problem, combo: Sequence[tuple[str, str]], goals: Sequence[str]
                  ) -> tuple[float, list[float]]:
    """Eq. 4.32: Σ goodness(a, r, g, the agent's other assignments in the set)."""
    scores = []
    for i, ((a, r), g) in enumerate(zip(combo, goals, strict=True)):
        others = [AssignmentView(r2, p.views[g2]) for j, ((a2, r2), g2)
                  in enumerate(zip(combo, goals, strict=True)) if j != i and a2 == a]
        try:
            scores.append(p.scorer.score(a, r, p.views[g], others).value)
        except EvalError:
            scores.append(0.0)
    return sum(scores), scores


def omacs_objective(p: Problem, combo: Sequence[tuple[str, str]], goals: Sequence[str]
                    ) -> tuple[float, list[float]]:
    """Eq. 4.29: Σ_a (1/total(a)) score(a) - relays(a) (relays(a)/relays) (relays(a)/total(a)),
    score(a) = rcf of the agent's (primary-task) role (Eq. 4.28)."""
    m = p.scorer.m
    total: dict[str, int] = {}
    relays: dict[str, int] = {}
    primary = {r for g in goals if p.views[g].spec != p.secondary_spec
               for r in p.roles_for(g)}
    for (a, _), g in zip(combo, goals, strict=True):
        total[a] = total.get(a, 0) + 1
        if p.views[g].spec == p.secondary_spec:
            relays[a] = relays.get(a, 0) + 1
    score = {a: max((rcf(m.role_index[r], p.scorer.ledgers[a].possesses) for r in primary),
                    default=0.0) for a in total}
    n_relays = sum(relays.values())
    value = 0.0
    for a, t in total.items():
        rl = relays.get(a, 0)
        penalty = rl * (rl / n_relays) * (rl / t) if n_relays else 0.0
        value += score.get(a, 0.0) / t - penalty
    per = [value / len(goals)] * len(goals) if goals else []
    return value, per


def respects(p: Problem, combo: Sequence[tuple[str, str]], goals: Sequence[str]) -> bool:
    """The problem's policy holds for the set, taken in goal order."""
    assert p.policy is not None
    chosen: dict[str, list[str]] = {}
    for (a, _), g in zip(combo, goals, strict=True):
        if not p.policy(p, a, g, chosen):
            return False
        chosen.setdefault(a, []).append(g)
    return True


def _brute(p: Problem, rng: random.Random, objective: str) -> list[Proposal]:
    order = agent_order(p, rng)
    table = _table(p, order)
    goals = [g for g, opts in zip(p.goals, table, strict=True) if opts]
    table = [opts for opts in table if opts]
    n = 1
    for opts in table:
        n *= len(opts)
    if n > MAX_COMBINATIONS:
        raise ValueError(f"{n:,} combinations: too many for brute force (limit "
                         f"{MAX_COMBINATIONS:,}); use `exact`")
    score = czm_objective if objective == "czm" else omacs_objective
    best: tuple[float, Sequence[tuple[str, str]], list[float]] | None = None
    for combo in itertools.product(*table):
        if p.policy is not None and not respects(p, combo, goals):
            continue
        value, per = score(p, combo, goals)
        if best is None or value > best[0] + 1e-12:
            best = (value, combo, per)
    if best is None:
        return []
    best_value, best_combo, _ = best
    out = []
    for (a, r), g in zip(best_combo, goals, strict=True):
        out.append(Proposal(a, r, g, p.score(a, r, g)))
        p.scorer.add(a, r, p.views[g])
    p.notes.append(f"{objective} objective {best_value:.6g} over {n:,} combinations")
    return out


def brute_force_omacs(p: Problem, rng: random.Random) -> list[Proposal]:
    return _brute(p, rng, "omacs")


def brute_force_czm(p: Problem, rng: random.Random) -> list[Proposal]:
    return _brute(p, rng, "czm")
