"""The vectorised evaluator: the same expression AST evaluated over numpy arrays - many
agents, or many experiment runs, at once (issue 6's CMS runs).

Agent values are float arrays; goal keys are object arrays of strings; ``sums`` gives the
value of each `sum(...)` node as an array (the caller maintains them incrementally, as in
:mod:`gmodsctl.czm.scoring`); ``count`` the number of assignments. Booleans are bool
arrays; strings may be numpy unicode arrays (fast) or object arrays. A missing table key
without `?` raises, as the scalar evaluator does; a division by zero gives NaN in that
element (both branches of an `if` are computed) and :func:`checked` raises when one
reaches the result.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gmodsctl.czm.scalar import EvalError, Missing
from gmodsctl.model import expr as E
from gmodsctl.model.spec import Model

Arr = Any  # numpy arrays (float, bool or object)


@dataclass
class VecEnv:
    model: Model
    n: int
    agent: Mapping[str, Arr]
    goal: Mapping[str, Arr]
    spec: Arr
    role_contains: Mapping[str, float] = field(default_factory=dict)
    sums: Mapping[int, Arr] = field(default_factory=dict)
    count: Arr | None = None
    pmfs: Callable[[str], Arr] | None = None
    pmf_names: frozenset[str] = frozenset()
    locals: dict[str, Arr] = field(default_factory=dict)


def evaluate_vec(e: E.Expr, env: VecEnv) -> Arr:
    match e:
        case E.Num(value=v):
            return np.full(env.n, v, dtype=float)
        case E.Str(value=s):
            return np.full(env.n, s, dtype=object)
        case E.Ref(path=path):
            return _ref(path, env)
        case E.Index(table=t, key=k):
            return _lookup(env, t, evaluate_vec(k, env), None)
        case E.Default(expr=E.Index(table=t, key=k), default=d):
            return _lookup(env, t, evaluate_vec(k, env), evaluate_vec(d, env))
        case E.Default(expr=x, default=d):
            try:
                return evaluate_vec(x, env)
            except Missing:
                return evaluate_vec(d, env)
        case E.Neg(operand=o):
            return -evaluate_vec(o, env)
        case E.Not(operand=o):
            return ~evaluate_vec(o, env).astype(bool)
        case E.Binary(op=op, left=lft, right=r):
            return _binary(op, evaluate_vec(lft, env), evaluate_vec(r, env))
        case E.Call(fn=fn, args=args):
            return _call(fn, [evaluate_vec(a, env) for a in args])
        case E.If(cond=c, then=t, orelse=o):
            cond = evaluate_vec(c, env).astype(bool)
            return np.where(cond, evaluate_vec(t, env), evaluate_vec(o, env))
        case E.Let(bindings=bs, body=b):
            saved = dict(env.locals)
            try:
                for name, value in bs:
                    env.locals[name] = evaluate_vec(value, env)
                return evaluate_vec(b, env)
            finally:
                env.locals = saved
        case E.Sum():
            if id(e) in env.sums:
                return np.asarray(env.sums[id(e)], dtype=float)
            raise EvalError("the vectorised evaluator needs the value of every sum")
        case E.Count():
            if env.count is None:
                raise EvalError("the vectorised evaluator needs count(assignments)")
            return np.asarray(env.count, dtype=float)
    raise EvalError(f"cannot evaluate {e!r}")


def _ref(path: tuple[str, ...], env: VecEnv) -> Arr:
    head = path[0]
    if len(path) == 1:
        if head in env.locals:
            return env.locals[head]
        if head in env.pmf_names and env.pmfs is not None:
            return env.pmfs(head)
        raise EvalError(f"unknown name '{head}'")
    if head == "agent":
        if path[1] in env.agent:
            return np.asarray(env.agent[path[1]], dtype=float)
        if path[1] in env.model.capability_names:
            return np.zeros(env.n)
        raise EvalError(f"the agents have no value for '{path[1]}'")
    if head == "goal":
        if path[1] == "spec":
            return env.spec
        if path[1] in env.goal:
            return env.goal[path[1]]
        raise Missing(f"no goal key '{path[1]}'")
    if head == "role":
        if path[1] in env.role_contains:
            return np.full(env.n, env.role_contains[path[1]], dtype=float)
        raise Missing(f"the role does not contain '{path[1]}'")
    raise EvalError(f"unknown name '{'.'.join(path)}'")


def _lookup(env: VecEnv, table: str, key: Arr, default: Arr | None) -> Arr:
    t = env.model.table_index.get(table)
    if t is None:
        raise EvalError(f"unknown table '{table}'")
    mapping = dict(t.entries)
    keys = np.asarray(key)
    values = list(mapping.values())
    numeric = all(not isinstance(v, str) for v in values)
    out = np.empty(keys.shape, dtype=float if numeric else object)
    covered = np.zeros(keys.shape, dtype=bool)
    for k, v in mapping.items():  # a few table keys: one vectorised comparison each
        mask = keys == k
        out[mask] = v
        covered |= mask
    if not covered.all():
        if default is None:
            raise Missing(f"table '{table}' has no key {keys[~covered].flat[0]!r}")
        out[~covered] = np.asarray(default)[~covered]
    return out


def _binary(op: str, a: Arr, b: Arr) -> Arr:
    if op == "and":
        return a.astype(bool) & b.astype(bool)
    if op == "or":
        return a.astype(bool) | b.astype(bool)
    if op == "==":
        return np.asarray(a == b, dtype=bool)
    if op == "!=":
        return np.asarray(a != b, dtype=bool)
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if op == "/":
        # NaN where the divisor is 0: an `if` may discard that element; a NaN that
        # reaches the result is the caller's division by zero (see `checked`)
        out = np.full(np.broadcast(x, y).shape, np.nan)
        np.divide(x, y, out=out, where=y != 0)
        return out
    return {"+": np.add, "-": np.subtract, "*": np.multiply, "<": np.less,
            "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal}[op](x, y)


def checked(result: Arr) -> Arr:
    """A goodness or PMF value: NaN anywhere means a division by zero was selected."""
    arr = np.asarray(result, dtype=float)
    if np.isnan(arr).any():
        raise EvalError("division by zero")
    return arr


def _call(fn: str, xs: list[Arr]) -> Arr:
    if fn == "num":
        try:
            return np.asarray([float(v) for v in np.asarray(xs[0], dtype=object)], dtype=float)
        except ValueError:
            raise EvalError("num(...): not a number") from None
    ys = [np.asarray(x, dtype=float) for x in xs]
    if fn == "min":
        return np.minimum.reduce(ys)
    if fn == "max":
        return np.maximum.reduce(ys)
    if fn == "abs":
        return np.abs(ys[0])
    if fn == "sqrt":
        if np.any(ys[0] < 0):
            raise EvalError("sqrt of a negative number")
        return np.sqrt(ys[0])
    if fn == "pow":
        with np.errstate(over="raise", invalid="raise"):
            try:
                return np.power(ys[0], ys[1])
            except FloatingPointError as err:
                raise EvalError(f"pow: {err}") from None
    raise EvalError(f"unknown function '{fn}'")


def goodness_vec(m: Model, role: Any, agent: Mapping[str, float], goal: Mapping[str, str],
                 spec: str, n: int, sums: Mapping[int, Arr], count: Arr) -> Arr:
    """goodness (Def. 4.12) of one (agent, role, goal) under ``n`` sets of assignments at
    once, given each set's `sum` values and sizes: the PMFs in `uses` order (the ones
    they utilize first, C4.9), then the role's expression - the scalar
    :func:`gmodsctl.czm.goodness.goodness` after its Constraint 4.13 zero cases. NaN
    where a selected division by zero makes the scalar evaluator raise."""
    base = {k: np.full(n, v, dtype=float) for k, v in agent.items()}
    goal_arr = {k: np.full(n, v, dtype=object) for k, v in goal.items()}
    spec_arr = np.full(n, spec, dtype=object)
    memo: dict[str, Arr] = {}

    def env(agent_values: Mapping[str, Arr], names: frozenset[str]) -> VecEnv:
        return VecEnv(m, n, agent=agent_values, goal=goal_arr, spec=spec_arr,
                      role_contains=dict(role.contains), sums=sums, count=count,
                      pmfs=pmf, pmf_names=names)

    def pmf(name: str) -> Arr:
        if name not in memo:
            f = m.pmf_index[name]
            memo[name] = np.asarray(evaluate_vec(f.body, env(base, frozenset(f.utilizes))),
                                    dtype=float)
        return memo[name]

    moderated = dict(base)
    for u in role.uses:
        if u in m.pmf_index:
            moderated[m.pmf_index[u].moderates] = pmf(u)
    return np.asarray(evaluate_vec(role.goodness, env(moderated, frozenset(role.uses))),
                      dtype=float)
