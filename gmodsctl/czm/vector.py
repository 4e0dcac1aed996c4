"""The vectorised evaluator: the same expression AST evaluated over numpy arrays - many
agents, or many experiment runs, at once (issue 6's CMS runs).

Agent values are float arrays; goal keys are object arrays of strings; ``sums`` gives the
value of each `sum(...)` node as an array (the caller maintains them incrementally, as in
:mod:`gmodsctl.czm.scoring`); ``count`` the number of assignments. Booleans are bool
arrays; strings may be numpy unicode arrays (fast) or object arrays. ``n`` may be a shape
instead of a count: the arrays then broadcast against it (the CMS runs give goal keys
per run, ``(runs, 1)``, and attributes per reviewer, ``(1, reviewers)``), and every
element of the shape is one evaluation - a value read from a smaller array stands for
each element it broadcasts to, so an error is raised iff some live element raises it.
Evaluation is lazy exactly where the scalar evaluator is (masked `if`, `and`, `or`,
`?`), so both raise the same errors for the same expression and environment
(property-tested over the whole language and over broadcast shapes,
tests/czm/test_one_semantics.py).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import field
from typing import Any

import numpy as np

from gmodsctl._dataclass import dataclass
from gmodsctl.czm.scalar import EvalError, Missing
from gmodsctl.czm.scalar import _call as scalar_call
from gmodsctl.model import expr as E
from gmodsctl.model.spec import Model
from gmodsctl.model.types import read as read_typed

Arr = Any  # numpy arrays (float, bool or object)


@dataclass
class VecEnv:
    model: Model
    n: int | tuple[int, ...]
    agent: Mapping[str, Arr]
    goal: Mapping[str, Arr]
    spec: Arr
    role_contains: Mapping[str, float] = field(default_factory=dict)
    sums: Mapping[int, Arr] = field(default_factory=dict)
    count: Arr | None = None
    pmfs: Callable[[str], Arr] | None = None
    pmf_names: frozenset[str] = frozenset()
    locals: dict[str, Arr] = field(default_factory=dict)


def evaluate_vec(e: E.Expr, env: VecEnv, live: Arr | None = None) -> Arr:
    """The value of ``e`` for every element; ``live`` marks the elements whose value is
    used (None: all). Exactly the scalar evaluator's laziness: `if` evaluates each branch
    only for the elements that take it, `and`/`or` their right side only where the left
    does not decide, `?` its default only where the left side is missing - so a partial
    operation (division by zero, sqrt of a negative, pow outside its domain, num of a
    non-number, a missing table key) raises exactly when the scalar evaluator would for
    some live element, and never for an element whose value is discarded."""
    if live is None:
        live = np.ones(env.n, dtype=bool)
    match e:
        case E.Num(value=v):
            return np.full(env.n, v, dtype=float)
        case E.Str(value=s):
            return np.full(env.n, s, dtype=object)
        case E.Ref(path=path):
            return _ref(path, env)
        case E.Index(table=t, key=k):
            return _lookup(env, t, evaluate_vec(k, env, live), None, live)
        case E.Default(expr=x, default=d):
            return _default(x, d, env, live)
        case E.Neg(operand=o):
            return -np.asarray(evaluate_vec(o, env, live), dtype=float)
        case E.Not(operand=o):
            return ~np.asarray(evaluate_vec(o, env, live)).astype(bool)
        case E.Binary(op="and", left=lft, right=r):
            a = np.asarray(evaluate_vec(lft, env, live)).astype(bool)
            return a & np.asarray(evaluate_vec(r, env, live & a)).astype(bool)
        case E.Binary(op="or", left=lft, right=r):
            a = np.asarray(evaluate_vec(lft, env, live)).astype(bool)
            return a | np.asarray(evaluate_vec(r, env, live & ~a)).astype(bool)
        case E.Binary(op=op, left=lft, right=r):
            return _binary(op, evaluate_vec(lft, env, live), evaluate_vec(r, env, live), live)
        case E.Call(fn=fn, args=args):
            return _call(fn, [evaluate_vec(a, env, live) for a in args], live)
        case E.If(cond=c, then=t, orelse=o):
            cond = np.asarray(evaluate_vec(c, env, live)).astype(bool)
            return np.where(cond, evaluate_vec(t, env, live & cond),
                            evaluate_vec(o, env, live & ~cond))
        case E.Let(bindings=bs, body=b):
            saved = dict(env.locals)
            try:
                for name, value in bs:
                    env.locals[name] = evaluate_vec(value, env, live)
                return evaluate_vec(b, env, live)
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


def _default(x: E.Expr, d: E.Expr, env: VecEnv, live: Arr) -> Arr:
    """``x ? d``: d for the elements where x reads something missing. A goal key or role
    characteristic is missing for all elements alike; a table key per element, so a
    table lookup fills in d where its key is absent (as the scalar `?` per agent)."""
    if isinstance(x, E.Index):
        key = evaluate_vec(x.key, env, live)
        return _lookup(env, x.table, key, lambda where: evaluate_vec(d, env, where), live)
    try:
        return evaluate_vec(x, env, live)
    except Missing:
        pass
    # some element's x is missing: decide element by element (rare; exact)
    shape = live.shape
    out: list[Any] = [None] * live.size
    fallback = np.zeros(shape, dtype=bool)
    for i in np.flatnonzero(live):
        one = np.zeros(shape, dtype=bool)
        one.flat[i] = True
        try:
            out[i] = np.broadcast_to(np.asarray(evaluate_vec(x, env, one)), shape).flat[i]
        except Missing:
            fallback.flat[i] = True
    dv = np.broadcast_to(np.asarray(evaluate_vec(d, env, fallback)), shape) \
        if fallback.any() else np.zeros(shape)
    vals = [dv.flat[i] if fallback.flat[i] else (out[i] if out[i] is not None else 0.0)
            for i in range(live.size)]
    return np.asarray(vals, dtype=object if any(isinstance(v, str) for v in vals)
                      else float).reshape(shape)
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


def _lookup(env: VecEnv, table: str, key: Arr, default: Callable[[Arr], Arr] | None,
            live: Arr) -> Arr:
    t = env.model.table_index.get(table)
    if t is None:
        raise EvalError(f"unknown table '{table}'")
    keys = np.asarray(key)
    values = [v for _, v in t.entries]
    numeric = all(not isinstance(v, str) for v in values)
    out = np.zeros(keys.shape, dtype=float) if numeric else np.full(keys.shape, "", dtype=object)
    covered = np.zeros(keys.shape, dtype=bool)
    for k, v in t.entries:  # a few table keys: one vectorised comparison each
        mask = np.asarray(keys == k, dtype=bool) & ~covered
        out[mask] = v
        covered |= mask
    missing = ~covered & live
    if missing.any():
        if missing.shape != keys.shape:   # a smaller key array: per element from here on
            keys = np.broadcast_to(keys, missing.shape)
            out = np.broadcast_to(out, missing.shape).copy()
        if default is None:
            raise Missing(f"table '{table}' has no key {keys[missing].flat[0]!r}")
        dv = np.asarray(default(missing))
        if dv.dtype == object and out.dtype != object:
            out = out.astype(object)
        out[missing] = dv[missing]
    return out


def _binary(op: str, a: Arr, b: Arr, live: Arr) -> Arr:
    if op == "==":
        return np.asarray(a == b, dtype=bool)
    if op == "!=":
        return np.asarray(a != b, dtype=bool)
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if op == "/":
        if np.any((y == 0) & live):
            raise EvalError("division by zero")
        out = np.zeros(np.broadcast(x, y).shape)
        np.divide(x, y, out=out, where=y != 0)
        return out
    return {"+": np.add, "-": np.subtract, "*": np.multiply, "<": np.less,
            "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal}[op](x, y)


def checked(result: Arr) -> Arr:
    """A goodness or PMF value as floats (every partial operation already raised for the
    elements whose value is used)."""
    return np.asarray(result, dtype=float)


def _num_of(v: Any) -> float:
    """num(v) of one element: the scalar evaluator's own num (one definition)."""
    if isinstance(v, np.floating | np.integer):
        v = float(v)
    return float(scalar_call("num", [v]))


def _call(fn: str, xs: list[Arr], live: Arr) -> Arr:
    if fn == "num":
        raw = np.broadcast_to(np.asarray(xs[0], dtype=object), live.shape)
        out = np.zeros(live.shape, dtype=float)
        for i in np.flatnonzero(live):
            out.flat[i] = _num_of(raw.flat[i])
        return out
    ys = [np.asarray(x, dtype=float) for x in xs]
    if fn == "min":
        return functools.reduce(np.minimum, ys)
    if fn == "max":
        return functools.reduce(np.maximum, ys)
    if fn == "abs":
        return np.abs(ys[0])
    if fn == "sqrt":
        if np.any((ys[0] < 0) & live):
            raise EvalError("sqrt of a negative number")
        return np.sqrt(np.where(ys[0] < 0, 0.0, ys[0]))
    if fn == "pow":
        import math

        x, y = (np.broadcast_to(v, live.shape) for v in ys)
        out = np.zeros(live.shape)
        for i in np.flatnonzero(live):  # math.pow element by element: its errors exactly
            try:
                out.flat[i] = math.pow(float(x.flat[i]), float(y.flat[i]))
            except (OverflowError, ValueError) as err:
                raise EvalError(f"pow: {err}") from None
        return out
    raise EvalError(f"unknown function '{fn}'")


def _goal_arr(m: Model, spec: str, key: str, text: str, n: int) -> Arr:
    """A goal key for ``n`` sets: its text, or what a typed key's text denotes (issue
    26; the scalar evaluator's ``_goal_key``)."""
    typed = m.typed_params.get((spec, key)) if m.typed_params else None
    if typed is None:
        return np.full(n, text, dtype=object)
    try:
        value = read_typed(typed, text)
    except ValueError as err:
        raise EvalError(f"goal {spec}.{key} = {text!r}: {err}") from None
    return np.full(n, value, dtype=bool if isinstance(value, bool) else float)


def goodness_vec(m: Model, role: Any, agent: Mapping[str, float], goal: Mapping[str, str],
                 spec: str, n: int, sums: Mapping[int, Arr], count: Arr,
                 finite_pmfs: bool = False) -> Arr:
    """goodness (Def. 4.12) of one (agent, role, goal) under ``n`` sets of assignments at
    once, given each set's `sum` values and sizes: the PMFs in `uses` order (the ones
    they utilize first, C4.9), then the role's expression - the scalar
    :func:`gmodsctl.czm.goodness.goodness` after its Constraint 4.13 zero cases. NaN
    where a selected division by zero makes the scalar evaluator raise; with
    ``finite_pmfs`` also where a PMF it evaluated is not finite (the scalar evaluator
    raises NonFinite there)."""
    base = {k: np.full(n, v, dtype=float) for k, v in agent.items()}
    goal_arr = {k: _goal_arr(m, spec, k, v, n) for k, v in goal.items()}
    spec_arr = np.full(n, spec, dtype=object)
    memo: dict[str, Arr] = {}

    def env(agent_values: Mapping[str, Arr], names: frozenset[str]) -> VecEnv:
        return VecEnv(m, n, agent=agent_values, goal=goal_arr, spec=spec_arr,
                      role_contains=dict(role.contains), sums=sums, count=count,
                      pmfs=pmf, pmf_names=names)

    bad = np.zeros(n, dtype=bool)

    def pmf(name: str) -> Arr:
        nonlocal bad
        if name not in memo:
            f = m.pmf_index[name]
            memo[name] = np.asarray(evaluate_vec(f.body, env(base, frozenset(f.utilizes))),
                                    dtype=float)
            if finite_pmfs:
                bad = bad | ~np.isfinite(memo[name])
        return memo[name]

    moderated = dict(base)
    for u in role.uses:
        if u in m.pmf_index:
            moderated[m.pmf_index[u].moderates] = pmf(u)
    out = np.asarray(evaluate_vec(role.goodness, env(moderated, frozenset(role.uses))),
                     dtype=float)
    if finite_pmfs and bad.any():
        out = np.where(bad, np.nan, out)
    return out
