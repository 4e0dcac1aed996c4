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

import numpy as np

from gmodsctl.allocate.base import Problem, Proposal, agent_order
from gmodsctl.allocate.exact_search import read_keys
from gmodsctl.czm.goodness import rcf
from gmodsctl.czm.scalar import AssignmentView, EvalError

MAX_COMBINATIONS = 2_000_000
PACK_LIMIT = 2.0 ** 62
"""Count states are packed into one int64 while the mixed radix fits."""


def _table(p: Problem, order: list[str]) -> list[list[tuple[str, str]]]:
    """Table 4.4: for each goal, the (agent, role) pairs that can achieve it. Goals of
    one spec whose read keys are equal score alike (`exact`'s kinds), so each agent is
    scored once per kind."""
    keys = read_keys(p)
    memo: dict[tuple[object, ...], float] = {}
    out = []
    for goal in p.goals:
        view = p.views[goal]
        kind = (view.spec, tuple(sorted((k, v) for k, v in dict(view.values).items()
                                        if k in keys)))
        opts = []
        for a in order:
            for r in p.roles_for(goal):
                got = memo.get((a, r, kind))
                if got is None:
                    got = memo[(a, r, kind)] = p.score(a, r, goal)
                if got > 0:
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


class OmacsObjective:
    """Eq. 4.29: Σ_a (1/total(a)) score(a) - relays(a) (relays(a)/relays) (relays(a)/total(a)),
    score(a) = rcf of the agent's (primary-task) role (Eq. 4.28). What does not change
    between combinations (which goals are relays, each agent's score) is computed once.

    Φ is read as the agents' whole assignment sets - their current assignments plus the
    combination ("assigned(Φ) is the set of agents that are currently assigned", §4.5.2);
    ``batch=True`` reads it as the combination alone (docs/allocation.md)."""

    def __init__(self, p: Problem, goals: Sequence[str], batch: bool = False) -> None:
        m = p.scorer.m
        self.secondary = [p.views[g].spec == p.secondary_spec for g in goals]
        primary = {r for g in goals if p.views[g].spec != p.secondary_spec
                   for r in p.roles_for(g)}
        self.scores = {a: max((rcf(m.role_index[r], led.possesses) for r in primary),
                              default=0.0) for a, led in p.scorer.ledgers.items()}
        self.base: dict[str, tuple[int, int]] = {}
        if not batch:
            for a in p.agents:
                held = p.scorer.ledgers[a].assignments
                if held:
                    self.base[a] = (len(held),
                                    sum(x.goal.spec == p.secondary_spec for x in held))

    def __call__(self, combo: Sequence[tuple[str, str]]) -> float:
        counts: dict[str, list[int]] = {a: list(c) for a, c in self.base.items()}
        for (a, _), sec in zip(combo, self.secondary, strict=True):
            c = counts.setdefault(a, [0, 0])
            c[0] += 1
            c[1] += sec
        return self.of_counts([(a, t, rl) for a, (t, rl) in counts.items()])

    def of_counts(self, counts: Sequence[tuple[str, int, int]]) -> float:
        """The value from each agent's (tasks, relays): all Eq. 4.29 depends on."""
        n_relays = sum(rl for _, _, rl in counts)
        value = 0.0
        for a, t, rl in counts:
            penalty = rl * (rl / n_relays) * (rl / t) if n_relays else 0.0
            value += self.scores[a] / t - penalty
        return value

    def first_best(self, table: Sequence[Sequence[tuple[str, str]]]
                   ) -> tuple[float, list[tuple[str, str]], int]:
        """What enumerating every combination returns - the first, in
        ``itertools.product`` order, whose value is the maximum (within 1e-12) - found over
        the agents' (tasks, relays) counts instead: the count states reachable after each
        goal, layer by layer (numpy rows, one per state), each layer's best completion
        from the next, then the first option at each goal that can still reach the
        maximum. Returns the value, the combination and the number of count states."""
        agents = list(dict.fromkeys([*self.base, *(a for opts in table for a, _ in opts)]))
        at = {a: i for i, a in enumerate(agents)}
        n = len(table)
        base = np.array([x for a in agents for x in self.base.get(a, (0, 0))], dtype=np.int64)
        # a state is one integer in mixed radix (dimension d ranges over base_d plus how
        # many goals can add to it), when that fits; rows are decoded for the leaves
        span = np.ones(2 * len(agents), dtype=np.int64)
        for i, opts in enumerate(table):
            for a in {a for a, _ in opts}:
                span[2 * at[a]] += 1
                span[2 * at[a] + 1] += int(self.secondary[i])
        weights: np.ndarray = np.ones(len(span), dtype=np.int64)
        for d in range(len(span) - 2, -1, -1):
            weights[d] = weights[d + 1] * span[d + 1]
        packed = float(np.prod(span.astype(float))) < PACK_LIMIT
        if not packed:   # too many dimensions for one integer: rows of counts instead
            weights = np.eye(len(span), dtype=np.int64)
        layers: list[np.ndarray] = [np.zeros((1,) if packed else (1, len(span)),
                                             dtype=np.int64)]
        links: list[np.ndarray] = []
        total = 0
        for i, opts in enumerate(table):
            cur = layers[-1]
            total += len(cur)
            if total >= MAX_COMBINATIONS:
                raise ValueError(f"more than {MAX_COMBINATIONS:,} count states: too "
                                 "many for brute force")
            delta = np.array([weights[2 * at[a]] + (weights[2 * at[a] + 1]
                                                    if self.secondary[i] else 0)
                              for a, _ in opts], dtype=np.int64)
            nxt: np.ndarray
            if packed:
                nxt = (cur[:, None] + delta[None, :]).ravel()
                uniq, inverse = np.unique(nxt, return_inverse=True)
            else:
                nxt = (cur[:, None, :] + delta[None, :, :]).reshape(-1, len(span))
                uniq, inverse = np.unique(nxt, axis=0, return_inverse=True)
            layers.append(uniq)
            links.append(inverse.reshape(len(cur), len(opts)))
        if packed:
            codes = layers[-1]
            rows = np.empty((len(codes), len(span)), dtype=np.int64)
            for d in range(len(span)):
                rows[:, d] = (codes // weights[d]) % span[d]
        else:
            rows = layers[-1]
        layers[-1] = rows + base[None, :]
        value = self._leaf_values(layers[-1], agents)
        values = [value]
        for link in reversed(links):
            values.append(values[-1][link].max(axis=1))
        values.reverse()
        top = float(values[0][0])
        combo: list[tuple[str, str]] = []
        state = 0
        for i in range(n):
            for o, (a, r) in enumerate(table[i]):
                child = int(links[i][state, o])
                if values[i + 1][child] >= top - 1e-12:
                    combo.append((a, r))
                    state = child
                    break
        return top, combo, total

    def _leaf_values(self, states: np.ndarray, agents: list[str]) -> np.ndarray:
        """:meth:`of_counts` of every row, adding the agents in the same order."""
        t, rl = states[:, 0::2].astype(float), states[:, 1::2].astype(float)
        n_relays = rl.sum(axis=1)
        out = np.zeros(len(states))
        with np.errstate(divide="ignore", invalid="ignore"):
            for j, a in enumerate(agents):
                penalty = np.where(n_relays > 0,
                                   rl[:, j] * (rl[:, j] / n_relays) * (rl[:, j] / t[:, j]), 0.0)
                term = self.scores[a] / t[:, j] - penalty
                out = np.where(t[:, j] > 0, out + term, out)
        return out


def omacs_objective(p: Problem, combo: Sequence[tuple[str, str]], goals: Sequence[str]
                    ) -> tuple[float, list[float]]:
    """Eq. 4.29 of one combination (the value, and an equal share of it per goal)."""
    value = OmacsObjective(p, goals)(combo)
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


def _brute(p: Problem, rng: random.Random, objective: str, by_counts: bool = True,
           batch: bool = False) -> list[Proposal]:
    """``by_counts``: Eq. 4.29 over count states (same result, see
    :meth:`OmacsObjective.first_best`); False enumerates every combination."""
    order = agent_order(p, rng)
    table = _table(p, order)
    goals = [g for g, opts in zip(p.goals, table, strict=True) if opts]
    table = [opts for opts in table if opts]
    n = 1
    for opts in table:
        n *= len(opts)
    if objective == "omacs" and by_counts and p.policy is None:
        value, first, states = OmacsObjective(p, goals, batch).first_best(table)
        return _accept(p, goals, first, f"omacs objective {value:.6g} over {n:,} "
                       f"combinations ({states:,} count states)")
    if n > MAX_COMBINATIONS:
        raise ValueError(f"{n:,} combinations: too many for brute force (limit "
                         f"{MAX_COMBINATIONS:,}); use `exact`")
    if objective == "czm":
        def score(combo: Sequence[tuple[str, str]]) -> float:
            return czm_objective(p, combo, goals)[0]
    else:
        score = OmacsObjective(p, goals, batch)
    best: tuple[float, Sequence[tuple[str, str]]] | None = None
    for combo in itertools.product(*table):
        if p.policy is not None and not respects(p, combo, goals):
            continue
        value = score(combo)
        if best is None or value > best[0] + 1e-12:
            best = (value, combo)
    if best is None:
        return []
    best_value, best_combo = best
    return _accept(p, goals, best_combo,
                   f"{objective} objective {best_value:.6g} over {n:,} combinations")


def _accept(p: Problem, goals: Sequence[str], combo: Sequence[tuple[str, str]], note: str
            ) -> list[Proposal]:
    out = []
    for (a, r), g in zip(combo, goals, strict=True):
        out.append(Proposal(a, r, g, p.score(a, r, g)))
        p.scorer.add(a, r, p.views[g])
    p.notes.append(note)
    return out


def brute_force_omacs(p: Problem, rng: random.Random) -> list[Proposal]:
    """Eq. 4.29 over the agents' whole assignment sets (current + new)."""
    return _brute(p, rng, "omacs")


def brute_force_omacs_batch(p: Problem, rng: random.Random) -> list[Proposal]:
    """Eq. 4.29 over the new combination alone: blind to what agents already hold."""
    return _brute(p, rng, "omacs", batch=True)


def brute_force_czm(p: Problem, rng: random.Random) -> list[Proposal]:
    return _brute(p, rng, "czm")
