"""The interval evaluator of the expression language (beside the scalar, vectorised and z3
ones, over the same AST): a sound over-approximation of the numbers an expression can
give when every agent value ranges over its declared range (the assumptions of
``verify``'s CzM check). ``check`` uses it to decide where a concrete counterexample is
worth looking for (:mod:`gmodsctl.check.ranges`); the proof stays in ``verify``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.model import expr as E

INF = math.inf


@dataclass(frozen=True, slots=True)
class Interval:
    """A closed range of reals ``[lo, hi]`` (infinite ends allowed)."""

    lo: float
    hi: float

    def __str__(self) -> str:
        def f(x: float) -> str:
            return "inf" if x == INF else "-inf" if x == -INF else f"{x:g}"
        return f"[{f(self.lo)}, {f(self.hi)}]"

    def within(self, lo: float, hi: float) -> bool:
        return lo <= self.lo and self.hi <= hi

    def has_zero(self) -> bool:
        return self.lo <= 0 <= self.hi


TOP = Interval(-INF, INF)
BOOL = Interval(0, 1)  # truth values are not numbers; only their hull is kept


def hull(a: Interval, b: Interval) -> Interval:
    return Interval(min(a.lo, b.lo), max(a.hi, b.hi))


def _mul(x: float, y: float) -> float:
    if x == 0 or y == 0:
        return 0.0  # 0 * inf is 0 here: the factor that is exactly 0 wins
    return x * y


def mul(a: Interval, b: Interval) -> Interval:
    ps = [_mul(x, y) for x in (a.lo, a.hi) for y in (b.lo, b.hi)]
    return Interval(min(ps), max(ps))


def div(a: Interval, b: Interval) -> Interval:
    if b.has_zero():
        return TOP
    inv = Interval(1 / b.hi, 1 / b.lo)
    return mul(a, inv)


@dataclass
class Divisor:
    """A division whose divisor's interval holds 0 (where a witness may divide by 0)."""

    node: E.Binary
    divisor: Interval


@dataclass
class IntervalEnv:
    """What an expression's names range over, for the range checks."""

    agent: Mapping[str, Interval]
    """agent.X: a capability's or attribute's declared range (or a used PMF's interval)."""
    keys: Mapping[str, Interval] = field(default_factory=dict)
    """goal.k (typed) and num(goal.k): the numbers a key denotes, from a typed key's
    range or a finite numeric domain (keys unbounded in some goal in scope absent)."""
    tables: Mapping[str, Interval] = field(default_factory=dict)
    pmfs: Mapping[str, Interval] = field(default_factory=dict)
    locals: dict[str, Interval] = field(default_factory=dict)
    divisors: list[Divisor] = field(default_factory=list)


def bound(e: E.Expr, env: IntervalEnv) -> Interval:
    """An interval holding every number ``e`` can be (TOP where nothing is known)."""
    match e:
        case E.Num(value=v):
            return Interval(v, v)
        case E.Ref(path=path):
            if len(path) == 1:
                return env.locals.get(path[0]) or env.pmfs.get(path[0]) or TOP
            if path[0] == "agent" and len(path) == 2:
                return env.agent.get(path[1], TOP)
            if path[0] == "goal" and len(path) == 2:
                return env.keys.get(path[1], TOP)   # a typed key's range (issue 26)
            return TOP
        case E.Index(table=t):
            return env.tables.get(t, TOP)
        case E.Default(expr=x, default=d):
            return hull(bound(x, env), bound(d, env))
        case E.Neg(operand=o):
            i = bound(o, env)
            return Interval(-i.hi, -i.lo)
        case E.If(then=t, orelse=o):
            bound(e.cond, env)
            return hull(bound(t, env), bound(o, env))
        case E.Let(bindings=bs, body=b):
            saved = dict(env.locals)
            try:
                for name, value in bs:
                    env.locals[name] = bound(value, env)
                return bound(b, env)
            finally:
                env.locals = saved
        case E.Sum(body=body):
            each = bound(body, env)  # any number of assignments (0 or more)
            return Interval(-INF if each.lo < 0 else 0.0, INF if each.hi > 0 else 0.0)
        case E.Count():
            return Interval(0, INF)
        case E.Call(fn=fn, args=args):
            return _call(fn, args, env)
        case E.Binary(op=op, left=left, right=right):
            lhs, rhs = bound(left, env), bound(right, env)
            if op == "+":
                return Interval(lhs.lo + rhs.lo, lhs.hi + rhs.hi)
            if op == "-":
                return Interval(lhs.lo - rhs.hi, lhs.hi - rhs.lo)
            if op == "*":
                return mul(lhs, rhs)
            if op == "/":
                if rhs.has_zero() and not (isinstance(right, E.Num) and right.value == 0):
                    env.divisors.append(Divisor(e, rhs))
                return div(lhs, rhs)
            return BOOL
        case E.Not():
            return BOOL
    return TOP


def _call(fn: str, args: tuple[E.Expr, ...], env: IntervalEnv) -> Interval:
    xs = [bound(a, env) for a in args]
    if fn == "num" and len(args) == 1:
        a = args[0]
        if isinstance(a, E.Ref) and len(a.path) == 2 and a.path[0] == "goal":
            return env.keys.get(a.path[1], TOP)
        if isinstance(a, E.Default) and isinstance(a.expr, E.Ref) and \
                len(a.expr.path) == 2 and a.expr.path[0] == "goal" and \
                isinstance(a.default, E.Str):
            try:
                d = float(a.default.value)
            except ValueError:
                return TOP
            return hull(env.keys.get(a.expr.path[1], TOP), Interval(d, d))
        return TOP
    if not xs:
        return TOP
    if fn == "min":
        return Interval(min(x.lo for x in xs), min(x.hi for x in xs))
    if fn == "max":
        return Interval(max(x.lo for x in xs), max(x.hi for x in xs))
    if fn == "abs":
        x = xs[0]
        if x.lo >= 0:
            return x
        if x.hi <= 0:
            return Interval(-x.hi, -x.lo)
        return Interval(0, max(-x.lo, x.hi))
    if fn == "sqrt":
        x = xs[0]
        return Interval(math.sqrt(max(x.lo, 0)), math.sqrt(x.hi) if x.hi >= 0 else 0)
    return TOP
