"""Goodness and PMFs in IEEE doubles, as the runtime computes them (issue 28: a proof over
the reals called ``1e308 * 10 - 1e308 * 10 + 0.5`` defined; Python computes NaN).

Every number is a pair (kind, value): kind FIN (value the real number), +inf, -inf or NaN,
with IEEE 754's rules for the special values - overflow beyond the largest double is an
infinity of its sign, inf - inf, 0 * inf and inf / inf are NaN, a comparison with NaN is
false, min/max keep the first of incomparable arguments (as Python's do), a finite
divisor 0 raises (Python's ZeroDivisionError), sqrt of a negative raises. Agent values,
table entries and ``num`` results are finite doubles. A running sum of finite bodies may
overflow to an infinity of the body's sign but is never NaN.

What this does not model: rounding. A finite result is the exact real result of its
(finite) operands, so a result within half an ulp of the largest double, or a divisor that
is non-zero in real arithmetic but rounds to 0, can differ from what runs; the runtime
refuses any NaN or infinite goodness or PMF loudly (``czm.scalar.NonFinite``), so such a
case is reported, never used (docs/verifier.md).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Any

import z3

from gmodsctl.model import Role
from gmodsctl.model import expr as E
from verifier.czm import MISSING, CzmChecker, CzmObligation, _Ctx
from verifier.z3api import Verdict

FIN, PINF, NINF, NAN = 0, 1, 2, 3
MAX = z3.RealVal(repr(sys.float_info.max))
OVER = z3.RealVal(2 ** 1024 - 2 ** 970)
"""An exact result rounds to an infinity from here on (half an ulp above the largest
double; the tie goes to the even neighbour, 2**1024, which is inf)."""
CHECK = "finite in IEEE doubles"


@dataclass(frozen=True)
class X:
    """An IEEE double: its kind and, when finite, its value."""

    k: Any
    r: Any


def fin(r: Any) -> X:
    return X(z3.IntVal(FIN), r)


def _zero(v: X) -> Any:
    return z3.And(v.k == FIN, v.r == 0)


BODY = z3.RealVal(2 ** 900)
"""A sum's bodies bounded by this in magnitude, over at most 2**63 assignments (an agent's
assignments are a Python list: at most ``sys.maxsize``), stay below 2**963: finite."""


def _rounded(s: Any) -> X:
    """A finite real result: an infinity where it overflows."""
    return X(z3.If(s >= OVER, PINF, z3.If(s <= -OVER, NINF, FIN)), s)


class IeeeChecker(CzmChecker):
    """The CzM evaluator over (kind, value) pairs; strings, keys, tables and ``?`` as in
    :class:`CzmChecker` (the side conditions of missing keys and of ``num`` are its own)."""

    # ---- values --------------------------------------------------------------------------
    def wrap(self, v: Any) -> Any:
        if isinstance(v, X) or not isinstance(v, z3.ArithRef):
            return v
        return fin(v)

    def ite(self, c: Any, x: Any, y: Any) -> Any:
        x, y = self.wrap(x), self.wrap(y)
        if isinstance(x, X) and isinstance(y, X):
            return X(z3.If(c, x.k, y.k), z3.If(c, x.r, y.r))
        return self.a.ite(c, x, y)

    @staticmethod
    def nan(x: X) -> Any:
        return x.k == NAN

    @staticmethod
    def inf(x: X) -> Any:
        return z3.Or(x.k == PINF, x.k == NINF)

    @staticmethod
    def pos(x: X) -> Any:
        return z3.Or(x.k == PINF, z3.And(x.k == FIN, x.r > 0))

    @staticmethod
    def neg_(x: X) -> Any:
        return z3.Or(x.k == NINF, z3.And(x.k == FIN, x.r < 0))

    def negate(self, x: X) -> X:
        return X(z3.If(x.k == PINF, NINF, z3.If(x.k == NINF, PINF, x.k)), -x.r)

    def add(self, x: X, y: X) -> X:
        s = _rounded(x.r + y.r)
        nan = z3.Or(self.nan(x), self.nan(y), z3.And(x.k == PINF, y.k == NINF),
                    z3.And(x.k == NINF, y.k == PINF))
        k = z3.If(nan, NAN, z3.If(z3.Or(x.k == PINF, y.k == PINF), PINF,
                                  z3.If(z3.Or(x.k == NINF, y.k == NINF), NINF, s.k)))
        return X(k, s.r)

    def mul(self, x: X, y: X) -> X:
        p = _rounded(x.r * y.r)
        nan = z3.Or(self.nan(x), self.nan(y), z3.And(self.inf(x), _zero(y)),
                    z3.And(_zero(x), self.inf(y)))
        same = z3.Or(z3.And(self.pos(x), self.pos(y)), z3.And(self.neg_(x), self.neg_(y)))
        k = z3.If(nan, NAN, z3.If(z3.Or(self.inf(x), self.inf(y)),
                                  z3.If(same, PINF, NINF), p.k))
        return X(k, p.r)

    def div(self, x: X, y: X, side: list[Any], guard: Any) -> X:
        side.append(("division by zero", z3.Implies(guard, z3.Not(
            z3.And(y.k == FIN, y.r == 0)))))
        q = _rounded(x.r / y.r)
        same = z3.Or(z3.And(self.pos(x), self.pos(y)), z3.And(self.neg_(x), self.neg_(y)))
        nan = z3.Or(self.nan(x), self.nan(y), z3.And(self.inf(x), self.inf(y)))
        k = z3.If(nan, NAN, z3.If(self.inf(x), z3.If(same, PINF, NINF),
                                  z3.If(self.inf(y), FIN, q.k)))
        return X(k, z3.If(self.inf(y), z3.RealVal(0), q.r))

    def lt(self, x: X, y: X) -> Any:
        return z3.And(z3.Not(self.nan(x)), z3.Not(self.nan(y)), z3.Or(
            z3.And(x.k == FIN, y.k == FIN, x.r < y.r),
            z3.And(x.k == NINF, y.k != NINF), z3.And(x.k == FIN, y.k == PINF)))

    def eq(self, x: X, y: X) -> Any:
        return z3.And(z3.Not(self.nan(x)), x.k == y.k, z3.Or(x.k != FIN, x.r == y.r))

    # ---- the evaluator -------------------------------------------------------------------
    def ev(self, e: E.Expr, c: _Ctx, side: list[Any], guard: Any) -> Any:
        a = self.a
        match e:
            case E.Num(value=v):
                return fin(a.num(v))
            case E.Ref():
                return self.wrap(super().ev(e, c, side, guard))
            case E.Index(table=t, key=k):
                key = self.ev(k, c, side, guard)
                return self.wrap(self.lookup(t, key.r if isinstance(key, X) else key, side,
                                             guard, None))
            case E.Default(expr=E.Ref(path=path), default=d) if len(path) >= 2 and \
                    path[-1] != "spec" and (path[0] == "goal" or path[0] in c.bound):
                present = self.has_key(path, c)
                return self.ite(present, self.ref(path, c),
                                self.ev(d, c, side, a.and_(guard, a.not_(present))))
            case E.Default(expr=x, default=d):
                return self.default(x, d, c, side, guard)
            case E.Neg(operand=o):
                return self.negate(self.wrap(self.ev(o, c, side, guard)))
            case E.Binary(op=op, left=lft, right=r) if op not in ("and", "or"):
                x, y = self.ev(lft, c, side, guard), self.ev(r, c, side, guard)
                if not (isinstance(x, X) and isinstance(y, X)):
                    return a.binop(op, x, y)    # strings (== and != only; check's types)
                return self.binary(op, x, y, side, guard)
            case E.Call(fn=fn, args=args):
                xs = [self.ev(x, c, side, guard) for x in args]
                return self.call(fn, xs, side, guard)
            case E.If(cond=cond, then=t, orelse=o):
                b = self.ev(cond, c, side, guard)
                return self.ite(b, self.ev(t, c, side, a.and_(guard, b)),
                                self.ev(o, c, side, a.and_(guard, a.not_(b))))
            case E.Sum(var=v, body=b):
                return self.sum(v, b, c, side, guard)
            case E.Count():
                n = a.real("count(assignments)")
                self.hyps += [n >= 0, n <= 2 ** 63]
                return fin(n)
        return super().ev(e, c, side, guard)

    def numerals(self) -> list[tuple[str, float]]:
        """The strings of domains and literals of the model that spell finite numbers."""
        got = getattr(self, "_numerals", None)
        if got is None:
            texts = {v for g in self.m.goals for p in g.params for v in (p.domain or ())}
            exprs = [r.goodness for r in self.m.roles if r.goodness is not None] + \
                [p.body for p in self.m.pmfs]
            texts |= {n.value for x in exprs for n in E.walk(x) if isinstance(n, E.Str)}
            got = []
            for t in sorted(texts):
                try:
                    v = float(t)
                except ValueError:
                    continue
                if math.isfinite(v):
                    got.append((t, v))
            self._numerals: list[tuple[str, float]] = got
        return got

    def binary(self, op: str, x: X, y: X, side: list[Any], guard: Any) -> Any:
        if op == "+":
            return self.add(x, y)
        if op == "-":
            return self.add(x, self.negate(y))
        if op == "*":
            return self.mul(x, y)
        if op == "/":
            return self.div(x, y, side, guard)
        if op == "==":
            return self.eq(x, y)
        if op == "!=":
            return z3.Not(self.eq(x, y))
        if op == "<":
            return self.lt(x, y)
        if op == ">":
            return self.lt(y, x)
        if op == "<=":
            return z3.Or(self.lt(x, y), self.eq(x, y))
        return z3.Or(self.lt(y, x), self.eq(x, y))

    def default(self, x: E.Expr, d: E.Expr, c: _Ctx, side: list[Any], guard: Any) -> Any:
        """As :meth:`CzmChecker.default`, over pairs."""
        a = self.a
        inner: list[Any] = []
        xv = self.ev(x, c, inner, guard)
        oks = [f for _, f in inner]
        firsts = [a.and_(*oks[:i], a.not_(f)) for i, (why, f) in enumerate(inner)
                  if why.startswith(MISSING)]
        if not firsts:
            side.extend(inner)
            return xv
        missing = a.or_(*firsts)
        others = [w for w, _ in inner if not w.startswith(MISSING)]
        side.append((others[0] if others else f"{MISSING} (under ?)",
                     a.implies(guard, a.or_(a.and_(*oks), missing))))
        dv = self.ev(d, c, side, a.and_(guard, missing))
        return self.ite(missing, dv, xv)

    def call(self, fn: str, xs: list[Any], side: list[Any], guard: Any) -> Any:
        a = self.a
        if fn == "num":
            if isinstance(xs[0], X):
                return xs[0]
            r = self.num(xs[0], side, guard)
            self.hyps.append(z3.And(r <= MAX, r >= -MAX))  # defined: a finite double
            if z3.is_string(xs[0]) and not z3.is_string_value(xs[0]):
                # num of a string the model names (a domain value, a literal) is that
                # string's number, as float() reads it
                for text, value in self.numerals():
                    self.hyps.append(z3.Implies(xs[0] == z3.StringVal(text),
                                                r == a.num(value)))
            return fin(r)
        ws: list[X] = [self.wrap(x) for x in xs]
        if fn in ("min", "max"):
            out = ws[0]
            for w in ws[1:]:
                better = self.lt(w, out) if fn == "min" else self.lt(out, w)
                out = self.ite(better, w, out)
            return out
        if fn == "abs":
            w = ws[0]
            return X(z3.If(self.inf(w), PINF, w.k), z3.If(w.r >= 0, w.r, -w.r))
        if fn == "sqrt":
            w = ws[0]
            side.append(("sqrt of a negative number", a.implies(guard, z3.Not(z3.Or(
                w.k == NINF, z3.And(w.k == FIN, w.r < 0))))))
            r, facts = a.sqrt(w.r)
            self.hyps.append(a.implies(w.r >= 0, a.and_(*facts)))
            return X(w.k, r)
        if fn == "pow":
            side.append(("pow of a value that is not a finite number",
                         a.implies(guard, z3.And(ws[0].k == FIN, ws[1].k == FIN))))
            return _rounded(self.pow(ws[0].r, ws[1].r, side, guard))
        raise ValueError(fn)

    def sum(self, var: str, body: E.Expr, c: _Ctx, side: list[Any], guard: Any) -> Any:
        """A running sum of the body over any number of assignments: a fresh pair. Of
        finite bodies it is finite or an infinity of their sign (never NaN); of bodies
        within 2**900, finite (:data:`BODY`)."""
        a = self.a
        c.bound[var] = {}
        inner: list[Any] = []
        saved = list(self.hyps)
        b = self.wrap(self.ev(body, c, inner, guard))
        local = self.hyps[len(saved):]
        side.extend(inner)
        del c.bound[var]
        s = X(z3.Int(f"sum.kind#{id(body)}#{len(self.hyps)}"), a.real(f"sum({var})"))
        facts = [s.k >= FIN, s.k <= NAN, z3.Implies(s.k == FIN, z3.And(s.r <= MAX,
                                                                      s.r >= -MAX))]
        hyps = list(saved) + local
        # what the body is where it is evaluated: under the guard, its conditions held
        ctx = hyps + [guard, *[f for _, f in inner]]
        if isinstance(b, X) and self.p.prove(ctx, b.k == FIN, check_vacuity=False).verdict \
                is Verdict.PROVED:
            facts.append(s.k != NAN)
            if self.p.prove(ctx, z3.And(b.r <= BODY, b.r >= -BODY),
                            check_vacuity=False).verdict is Verdict.PROVED:
                facts += [s.k == FIN, s.r <= 2 ** 963, s.r >= -(2 ** 963)]
            if self.p.prove(ctx, b.r >= 0, check_vacuity=False).verdict is Verdict.PROVED:
                facts += [s.k != NINF, z3.Implies(s.k == FIN, s.r >= 0)]
            elif self.p.prove(ctx, b.r <= 0, check_vacuity=False).verdict \
                    is Verdict.PROVED:
                facts += [s.k != PINF, z3.Implies(s.k == FIN, s.r <= 0)]
        self.hyps = hyps + facts
        c.shown[f"sum({var} in assignments: ...)"] = s.r
        return s

    def agent_vars(self, role: Role | None, c: _Ctx) -> None:
        """As the reals' checker, each value also a finite double."""
        super().agent_vars(role, c)
        for v in c.agent.values():
            if isinstance(v, z3.ArithRef):
                self.hyps.append(z3.And(v <= MAX, v >= -MAX))

    # ---- obligations ---------------------------------------------------------------------
    def finite_role(self, r: Role) -> CzmObligation | None:
        if r.goodness is None:
            return None
        c, side, g = self.goodness_term(r, r.goodness)
        return self._finite(f"role {r.name}", self.wrap(g), c, side)

    def finite_pmf(self, name: str) -> CzmObligation:
        self.hyps = []
        users = [r for r in self.m.roles if name in r.uses]
        c = _Ctx(users[0] if users else None, [g for r in users for g in r.achieves])
        self.agent_vars(None, c)
        side: list[Any] = []
        v = self.wrap(self.pmf_term(name, c, side))
        return self._finite(f"pmf {name}", v, c, side)

    def _finite(self, subject: str, v: Any, c: _Ctx, side: list[Any]) -> CzmObligation:
        """Where the expression is defined (its side conditions hold), its double is
        finite: not NaN, not an infinity."""
        a = self.a
        if not isinstance(v, X):
            return CzmObligation(subject, CHECK, Verdict.PROVED, "not a number: check's type")
        defined = a.and_(*[f for _, f in side])
        res = self.p.prove(self.hyps + [defined], v.k == FIN)
        detail = ""
        if res.verdict is Verdict.VIOLATED:
            kind = res.model.eval(v.k, model_completion=True)
            name = {PINF: "+inf", NINF: "-inf", NAN: "NaN"}.get(
                kind.as_long() if z3.is_int_value(kind) else -1, "not finite")
            shown = ", ".join(f"{n} = {_real(res.model, t)}" for n, t in c.shown.items())
            detail = f"gives {name} as the runtime computes it" + \
                (f" for {shown}" if shown else "")
        elif res.verdict is Verdict.UNKNOWN:
            detail = res.reason
        return CzmObligation(subject, CHECK, res.verdict, detail,
                             "agent values finite doubles in their declared ranges")

    def run(self) -> list[CzmObligation]:
        out: list[CzmObligation] = []
        for r in self.m.roles:
            ob = self.finite_role(r)
            if ob is not None:
                out.append(ob)
        for p in self.m.pmfs:
            out.append(self.finite_pmf(p.name))
        return out


def _real(model: Any, t: Any) -> str:
    from verifier.z3api import eval_real

    return eval_real(model, t)


__all__ = ["CHECK", "IeeeChecker"]
