"""The scalar evaluator of the expression language (one of several over the same AST).

Pure interpretation: nothing from a model can run code. Errors are values of
:class:`EvalError` naming what went wrong; a missing goal or table key raises
:class:`Missing`, which ``e ? d`` turns into ``d``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.model import expr as E
from gmodsctl.model.spec import Model
from gmodsctl.model.types import read as read_typed

Scalar = float | str | bool


class EvalError(Exception):
    """The expression is undefined here (division by zero, bad number, ...)."""


class NonFinite(Exception):
    """A goodness or PMF gave NaN or an infinity (IEEE overflow, inf - inf, 0 * inf): not a
    score, and not quietly a zero either - every caller refuses it loudly (issue 28). Not
    an :class:`EvalError`, which allocators read as "no score here"."""


class Missing(EvalError):
    """A goal key, characteristic or table key that is not there (caught by ``?``)."""


@dataclass(frozen=True)
class GoalView:
    """The goal an expression sees: its spec goal and parameter values."""

    spec: str
    values: Mapping[str, str]


@dataclass(frozen=True)
class AssignmentView:
    """The assignment an expression sees (Def. 4.12): a role for a goal."""

    role: str
    goal: GoalView


@dataclass
class Env:
    """What an expression can see (docs/language.md, 'Names')."""

    model: Model
    agent: Mapping[str, float]          # agent.X: capability scores and attribute values
    goal: GoalView
    role_contains: Mapping[str, float]
    assignments: Sequence[AssignmentView]
    pmfs: Callable[[str], float] | None = None   # value of a PMF in scope
    pmf_names: frozenset[str] = frozenset()
    locals: dict[str, Scalar] = field(default_factory=dict)
    bound: dict[str, AssignmentView] = field(default_factory=dict)
    sums: Mapping[int, float] | None = None
    """Precomputed values of `sum(...)` nodes over ``assignments`` (by ``id`` of the
    node): the incremental PMF sums of appendix D's complexity bound."""


def evaluate(e: E.Expr, env: Env) -> Scalar:
    match e:
        case E.Num(value=v):
            return v
        case E.Str(value=s):
            return s
        case E.Ref(path=path):
            return _ref(path, env)
        case E.Index(table=t, key=k):
            table = env.model.table_index.get(t)
            if table is None:
                raise EvalError(f"unknown table '{t}'")
            key = evaluate(k, env)
            if isinstance(key, bool):
                raise EvalError(f"table '{t}' looked up with a boolean")
            found = table.lookup(key)
            if found is None:
                raise Missing(f"table '{t}' has no key {key!r}")
            return found
        case E.Default(expr=x, default=d):
            try:
                return evaluate(x, env)
            except Missing:
                return evaluate(d, env)
        case E.Neg(operand=o):
            return -_num(evaluate(o, env), "-")
        case E.Not(operand=o):
            return not _bool(evaluate(o, env), "not")
        case E.Binary(op=op, left=left, right=right):
            return _binary(op, left, right, env)
        case E.Call(fn=fn, args=args):
            return _call(fn, [evaluate(a, env) for a in args])
        case E.If(cond=c, then=t, orelse=o):
            return evaluate(t, env) if _bool(evaluate(c, env), "if") else evaluate(o, env)
        case E.Let(bindings=bs, body=b):
            saved = dict(env.locals)
            try:
                for name, value in bs:
                    env.locals[name] = evaluate(value, env)
                return evaluate(b, env)
            finally:
                env.locals = saved
        case E.Sum(var=v, body=b):
            if env.sums is not None and id(e) in env.sums:
                return env.sums[id(e)]
            total = 0.0
            saved_b = env.bound.get(v)
            try:
                for a in env.assignments:
                    env.bound[v] = a
                    total += _num(evaluate(b, env), "sum")
            finally:
                if saved_b is None:
                    env.bound.pop(v, None)
                else:
                    env.bound[v] = saved_b
            return total
        case E.Count():
            return float(len(env.assignments))
    raise EvalError(f"cannot evaluate {e!r}")


def _ref(path: tuple[str, ...], env: Env) -> Scalar:
    head = path[0]
    if len(path) == 1:
        if head in env.locals:
            return env.locals[head]
        if head in env.pmf_names and env.pmfs is not None:
            return env.pmfs(head)
        raise EvalError(f"unknown name '{head}'")
    if head == "agent" and len(path) == 2:
        if path[1] in env.agent:
            return env.agent[path[1]]
        if path[1] in env.model.capability_names:
            return 0.0  # possesses nothing: score 0 (OMACS)
        raise EvalError(f"the agent has no value for attribute '{path[1]}'")
    if head == "goal" and len(path) == 2:
        return _goal_key(env.model, env.goal, path[1])
    if head == "role" and len(path) == 2:
        if path[1] in env.role_contains:
            return env.role_contains[path[1]]
        raise Missing(f"the role does not contain '{path[1]}'")
    if head in env.bound:
        a = env.bound[head]
        rest = path[1:]
        if rest == ("role",):
            return a.role
        if len(rest) == 2 and rest[0] == "goal":
            return _goal_key(env.model, a.goal, rest[1])
    raise EvalError(f"unknown name '{'.'.join(path)}'")


def _goal_key(model: Model, goal: GoalView, key: str) -> Scalar:
    """A goal key's value: its text, or for a typed key the number or truth value the
    text denotes (issue 26)."""
    if key == "spec":
        return goal.spec
    if key in goal.values:
        text = goal.values[key]
        typed = model.typed_params.get((goal.spec, key)) if model.typed_params else None
        if typed is None:
            return text
        try:
            return read_typed(typed, text)
        except ValueError as err:
            raise EvalError(f"goal {goal.spec}.{key} = {text!r}: {err}") from None
    raise Missing(f"goal {goal.spec} has no key '{key}'")


def _num(x: Scalar, where: str) -> float:
    if isinstance(x, bool) or not isinstance(x, float | int):
        raise EvalError(f"'{where}' needs a number, got {x!r}")
    return float(x)


def _bool(x: Scalar, where: str) -> bool:
    if not isinstance(x, bool):
        raise EvalError(f"'{where}' needs a boolean, got {x!r}")
    return x


def _binary(op: str, left: E.Expr, right: E.Expr, env: Env) -> Scalar:
    if op == "and":
        return _bool(evaluate(left, env), op) and _bool(evaluate(right, env), op)
    if op == "or":
        return _bool(evaluate(left, env), op) or _bool(evaluate(right, env), op)
    a, b = evaluate(left, env), evaluate(right, env)
    if op == "==":
        return a == b
    if op == "!=":
        return a != b
    x, y = _num(a, op), _num(b, op)
    if op == "+":
        return x + y
    if op == "-":
        return x - y
    if op == "*":
        return x * y
    if op == "/":
        if y == 0:
            raise EvalError("division by zero")
        return x / y
    if op == "<":
        return x < y
    if op == "<=":
        return x <= y
    if op == ">":
        return x > y
    return x >= y


def _call(fn: str, args: list[Scalar]) -> Scalar:
    if fn == "num":
        s = args[0]
        if isinstance(s, float | int) and not isinstance(s, bool):
            return float(s)
        try:
            value = float(str(s))
        except ValueError:
            raise EvalError(f"num({s!r}): not a number") from None
        if not math.isfinite(value):
            raise EvalError(f"num({s!r}): not a finite number")
        return value
    xs = [_num(a, fn) for a in args]
    if fn == "min":
        return min(xs)
    if fn == "max":
        return max(xs)
    if fn == "abs":
        return abs(xs[0])
    if fn == "sqrt":
        if xs[0] < 0:
            raise EvalError("sqrt of a negative number")
        return math.sqrt(xs[0])
    if fn == "pow":
        try:
            result = math.pow(xs[0], xs[1])
        except (OverflowError, ValueError) as err:
            raise EvalError(f"pow: {err}") from None
        return result
    raise EvalError(f"unknown function '{fn}'")
