"""goodness(role, agent, goal, assignments) (Def. 4.12) with Constraint 4.13's 0-cases,
PMFs (Def. 4.1) in `utilizes` order, and OMACS rcf (Eq. 3.1) for roles without one."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from gmodsctl._dataclass import dataclass
from gmodsctl.czm.scalar import AssignmentView, Env, EvalError, GoalView, NonFinite, evaluate
from gmodsctl.model import Role
from gmodsctl.model.spec import Model


@dataclass(frozen=True)
class Score:
    """A goodness or capability score with the reason it has that value."""

    value: float
    reason: str  # why it is what it is, for `--explain` and refusals


def rcf(role: Role, possesses: Mapping[str, float]) -> float:
    """Eq. 3.1: the geometric mean of the agent's scores over the required capabilities."""
    if not role.requires:
        return 1.0
    product = 1.0
    for c in role.requires:
        product *= possesses.get(c, 0.0)
    if product <= 0:
        return 0.0
    return float(product ** (1.0 / len(role.requires)))


def zero_case(m: Model, role: Role, spec: str, possesses: Mapping[str, float],
              has: Mapping[str, float]) -> str | None:
    """Constraint 4.13: why goodness is 0 by construction, or None."""
    if spec not in role.achieves:
        return f"role {role.name} does not achieve {spec}"
    for c in role.requires:
        if possesses.get(c, 0.0) <= 0:
            return f"lacks required capability {c}"
    for x in role.needs:
        if x not in has:
            return f"lacks needed attribute {x}"
    return None


def pmf_value(m: Model, name: str, role: Role, possesses: Mapping[str, float],
              has: Mapping[str, float], goal: GoalView,
              assignments: Sequence[AssignmentView], memo: dict[str, float],
              sums: Mapping[int, float] | None = None) -> float:
    """pmf(role, agent, goal, assignments) (Def. 4.1), PMFs it utilizes first (C4.9)."""
    if name in memo:
        return memo[name]
    pmf = m.pmf_index.get(name)
    if pmf is None:   # utilizes an undeclared PMF: unknown-name says so; no value here
        raise EvalError(f"pmf {name} is not declared")
    agent = {**possesses, **has}
    env = Env(m, agent, goal, dict(role.contains), assignments,
              pmfs=lambda n: pmf_value(m, n, role, possesses, has, goal, assignments, memo,
                                       sums),
              pmf_names=frozenset(pmf.utilizes), sums=sums)
    value = evaluate(pmf.body, env)
    if isinstance(value, bool) or not isinstance(value, float | int):
        raise EvalError(f"pmf {name} gave {value!r}, not a number")
    if not math.isfinite(value):
        raise NonFinite(f"pmf {name} gave {value!r} for goal {goal.spec} (an intermediate "
                        "value left the finite doubles)")
    memo[name] = float(value)
    return float(value)


def goodness(m: Model, role: Role, possesses: Mapping[str, float], has: Mapping[str, float],
             goal: GoalView, assignments: Sequence[AssignmentView],
             sums: Mapping[int, float] | None = None) -> Score:
    """Def. 4.12. ``assignments`` are the agent's relevant current assignments (not
    including the one being scored)."""
    why = zero_case(m, role, goal.spec, possesses, has)
    if why is not None:
        return Score(0.0, why)
    if role.goodness is None:
        value = rcf(role, possesses)
        return Score(value, f"rcf = {value:.4g} (Eq. 3.1)")
    memo: dict[str, float] = {}
    agent: dict[str, float] = {**possesses, **has}
    for u in role.uses:
        if u in m.pmf_index:
            agent[m.pmf_index[u].moderates] = pmf_value(m, u, role, possesses, has, goal,
                                                        assignments, memo, sums)
    env = Env(m, agent, goal, dict(role.contains), assignments,
              pmfs=lambda n: pmf_value(m, n, role, possesses, has, goal, assignments, memo,
                                       sums),
              pmf_names=frozenset(role.uses), sums=sums)
    result = evaluate(role.goodness, env)
    if isinstance(result, bool) or not isinstance(result, float | int):
        raise EvalError(f"goodness of {role.name} gave {result!r}, not a number")
    if not math.isfinite(result):
        raise NonFinite(f"goodness of {role.name} gave {result!r} for goal {goal.spec} (an "
                        "intermediate value left the finite doubles)")
    return Score(float(result), f"goodness = {float(result):.4g}")
