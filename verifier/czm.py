"""CzM checks through the same solver: for every role, goodness lies in [0, 1] (Def. 4.12)
on the branch where Constraint 4.13 consults it, and every goodness and PMF expression is
defined (no division by zero, no missing table key, no sqrt of a negative number).

The expression AST is evaluated into z3 terms (a third evaluator beside the scalar and
vectorised ones). Sums over assignments are abstracted by a fresh real whose sign is what
z3 can prove of the body for an arbitrary assignment; `num(s)` is any real.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import z3

from gmodsctl.model import Model, Role
from gmodsctl.model import expr as E
from verifier.z3api import Arith, Prover, Verdict, eval_real

DBL_MAX = z3.RealVal(repr(1.7976931348623157e308))

NUMERIC = z3.Concat(
    z3.Option(z3.Union(z3.Re("+"), z3.Re("-"))),
    z3.Union(z3.Concat(z3.Plus(z3.Range("0", "9")),
                       z3.Option(z3.Concat(z3.Re("."), z3.Star(z3.Range("0", "9"))))),
             z3.Concat(z3.Re("."), z3.Plus(z3.Range("0", "9")))),
    z3.Option(z3.Concat(z3.Union(z3.Re("e"), z3.Re("E")),
                        z3.Option(z3.Union(z3.Re("+"), z3.Re("-"))),
                        z3.Range("0", "9"), z3.Option(z3.Range("0", "9")))))
"""Strings that certainly spell a finite float: digits, a point, an exponent of at most
two digits (|value| < 1e100 for at most ~100 digits - finite)."""


MISSING = "key missing"
"""The reason of a side condition that ``?`` catches (a goal or table key that is not
there); every other reason is an error ``?`` lets through."""


@dataclass
class CzmObligation:
    subject: str          # "role Reviewer" / "pmf workload_pmf"
    check: str            # "goodness in [0, 1]" / "defined" / "by construction"
    verdict: Verdict
    detail: str = ""
    assumed: str = ""


@dataclass
class _Ctx:
    role: Role | None
    goals: list[str]
    agent: dict[str, Any] = field(default_factory=dict)
    pmf: dict[str, Any] = field(default_factory=dict)
    locals: dict[str, Any] = field(default_factory=dict)
    bound: dict[str, dict[str, Any]] = field(default_factory=dict)
    goal_vars: dict[str, Any] = field(default_factory=dict)
    shown: dict[str, Any] = field(default_factory=dict)


class CzmChecker:
    def __init__(self, model: Model, prover: Prover) -> None:
        self.m = model
        self.p = prover
        self.a = Arith()
        self.hyps: list[Any] = []

    # ---- the evaluator ------------------------------------------------------------------
    def ev(self, e: E.Expr, c: _Ctx, side: list[Any], guard: Any) -> Any:
        a = self.a
        match e:
            case E.Num(value=v):
                return a.num(v)
            case E.Str(value=s):
                return a.str_(s)
            case E.Ref(path=path):
                if len(path) >= 2 and path[-1] != "spec" and \
                        (path[0] == "goal" or path[0] in c.bound):
                    goals = c.goals if path[0] == "goal" else self.assignment_goals()
                    if not all(path[-1] in self.m.goal(g).keys for g in goals
                               if g in self.m.goal_index):
                        side.append((f"{MISSING} '{path[-1]}' in {'.'.join(path[:-1])}",
                                     a.implies(guard, self.has_key(path, c))))
                return self.ref(path, c)
            case E.Index(table=t, key=k):
                return self.lookup(t, self.ev(k, c, side, guard), side, guard, None)
            case E.Default(expr=E.Ref(path=path), default=d) if len(path) >= 2 and \
                    path[-1] != "spec" and (path[0] == "goal" or path[0] in c.bound):
                # `goal.k ? d`: d exactly where the goal's spec lacks k (as the runtime)
                present = self.has_key(path, c)
                return a.ite(present, self.ref(path, c),  # read only where present
                             self.ev(d, c, side, a.and_(guard, a.not_(present))))
            case E.Default(expr=x, default=d):
                return self.default(x, d, c, side, guard)
            case E.Neg(operand=o):
                return -self.ev(o, c, side, guard)
            case E.Not(operand=o):
                return a.not_(self.ev(o, c, side, guard))
            case E.Binary(op="and", left=lft, right=r):
                x = self.ev(lft, c, side, guard)
                return a.and_(x, self.ev(r, c, side, a.and_(guard, x)))
            case E.Binary(op="or", left=lft, right=r):
                x = self.ev(lft, c, side, guard)
                return a.or_(x, self.ev(r, c, side, a.and_(guard, a.not_(x))))
            case E.Binary(op=op, left=lft, right=r):
                x, y = self.ev(lft, c, side, guard), self.ev(r, c, side, guard)
                if op == "/":
                    side.append(("division by zero", a.implies(guard, y != 0)))
                return a.binop(op, x, y)
            case E.Call(fn=fn, args=args):
                xs = [self.ev(x, c, side, guard) for x in args]
                return self.call(fn, xs, side, guard)
            case E.If(cond=cond, then=t, orelse=o):
                b = self.ev(cond, c, side, guard)
                return a.ite(b, self.ev(t, c, side, a.and_(guard, b)),
                             self.ev(o, c, side, a.and_(guard, a.not_(b))))
            case E.Let(bindings=bs, body=b):
                saved = dict(c.locals)
                for n, bound_expr in bs:
                    c.locals[n] = self.ev(bound_expr, c, side, guard)
                out = self.ev(b, c, side, guard)
                c.locals = saved
                return out
            case E.Sum(var=v, body=b):
                return self.sum(v, b, c, side, guard)
            case E.Count():
                n = a.real("count(assignments)")
                self.hyps.append(n >= 0)
                return n
        raise ValueError(f"cannot encode {e!r}")

    def default(self, x: E.Expr, d: E.Expr, c: _Ctx, side: list[Any], guard: Any) -> Any:
        """``x ? d`` as the runtime evaluates it: x left to right, and d exactly where the
        *first* error x meets is a missing key (a goal or table key); any other first
        error is the whole expression's. x's side conditions, in evaluation order, give
        that first error: M = some missing-key condition fails while every condition
        before it holds. (Conditions of branches not taken hold by their guards.)"""
        a = self.a
        inner: list[Any] = []
        xv = self.ev(x, c, inner, guard)
        oks = [f for _, f in inner]
        firsts = []
        for i, (why, f) in enumerate(inner):
            if why.startswith(MISSING):
                firsts.append(a.and_(*oks[:i], a.not_(f)))
        if not firsts:  # nothing in x can be missing: the default is never taken
            side.extend(inner)
            return xv
        missing = a.or_(*firsts)
        others = [w for w, _ in inner if not w.startswith(MISSING)]
        side.append((others[0] if others else f"{MISSING} (under ?)",
                     a.implies(guard, a.or_(a.and_(*oks), missing))))
        dv = self.ev(d, c, side, a.and_(guard, missing))
        return a.ite(missing, dv, xv)

    def ref(self, path: tuple[str, ...], c: _Ctx) -> Any:
        a = self.a
        head = path[0]
        if len(path) == 1:
            if head in c.locals:
                return c.locals[head]
            return c.pmf[head]
        if head == "agent":
            return c.agent[path[1]]
        if head == "goal":
            if path[1] not in c.goal_vars:
                s = self.typed_key(f"goal.{path[1]}", path[1], c.goals) if \
                    path[1] != "spec" else None
                if s is None:
                    s = a.string(f"goal.{path[1]}")
                    if path[1] == "spec":
                        self.hyps.append(a.or_(*[s == a.str_(g) for g in c.goals]))
                    else:
                        self.hyps.append(self.domain(s, path[1], c.goals))
                c.goal_vars[path[1]] = s
                c.shown[f"goal.{path[1]}"] = s
            return c.goal_vars[path[1]]
        if head == "role" and c.role is not None:
            return a.num(dict(c.role.contains).get(path[1], 0.0))
        bound = c.bound[head]
        key = ".".join(path[1:])
        if key not in bound:
            goals = self.assignment_goals()
            typed = self.typed_key(f"{head}.{key}", key[5:], goals) if \
                key.startswith("goal.") and key != "goal.spec" else None
            if typed is not None:
                bound[key] = typed
                return typed
            s = a.string(f"{head}.{key}")
            bound[key] = s
            if key == "goal.spec":
                self.hyps.append(a.or_(*[s == a.str_(g) for g in goals]) if goals
                                 else a.boolv(True))
            elif key.startswith("goal."):
                self.hyps.append(self.domain(s, key[5:], goals))
        return bound[key]

    def typed_key(self, name: str, key: str, goals: list[str]) -> Any:
        """A typed key (issue 26) as the value expressions read: a real (an integer for
        ``int``) within its range - and within the finite doubles, since a value is a
        float parsed from text - or a truth value; None for a string key. check refuses
        a read over goals that type the key differently (expr-type), so one kind holds."""
        params = [p for g in goals if g in self.m.goal_index
                  for p in [self.m.goal(g).param(key)] if p is not None]
        if not params:    # never present here (read under `?`): the sort the model types it
            params = [p for g in self.m.goals for p in g.params if p.name == key]
        kinds = {p.type == "bool" for p in params}
        if not params or any(p.type == "string" for p in params) or len(kinds) > 1:
            return None
        self.a._n += 1
        if all(p.type == "bool" for p in params):
            return z3.Bool(f"{name}#{self.a._n}")
        r = z3.Real(f"{name}#{self.a._n}")
        facts = [r <= DBL_MAX, r >= -DBL_MAX]
        if all(p.range is not None for p in params):
            facts.append(z3.Or(*[z3.And(r >= self.a.num(p.range[0]), r <= self.a.num(p.range[1]))
                                 for p in params if p.range is not None]))
        if all(p.type == "int" for p in params):
            facts.append(z3.IsInt(r))
        self.hyps.append(z3.And(*facts))
        return r

    def assignment_goals(self) -> list[str]:
        """The goals an assignment can be to: those some role achieves."""
        return sorted({g for r in self.m.roles for g in r.achieves if g in self.m.goal_index})

    def has_key(self, path: tuple[str, ...], c: _Ctx) -> Any:
        """The goal read by ``path`` has the key: its spec is one of those declaring it."""
        a = self.a
        key = path[-1]
        goals = c.goals if path[0] == "goal" else self.assignment_goals()
        spec = self.ref((*path[:-1], "spec"), c)
        having = [g for g in goals if key in self.m.goal(g).keys]
        return a.or_(*[spec == a.str_(g) for g in having]) if having else a.boolv(False)

    def domain(self, s: Any, key: str, goals: list[str]) -> Any:
        a = self.a
        values: set[str] = set()
        for g in goals:
            p = self.m.goal(g).param(key) if g in self.m.goal_index else None
            if p is None:
                continue  # a goal without the key: read through `?` (has_key)
            if p.domain is None:
                return a.boolv(True)
            values |= set(p.domain)
        return a.or_(*[s == a.str_(v) for v in sorted(values)]) if values else a.boolv(True)

    def lookup(self, table: str, key: Any, side: list[Any], guard: Any, default: Any) -> Any:
        a = self.a
        t = self.m.table_index[table]
        entries = [(k, v) for k, v in t.entries]

        def is_key(k: Any) -> Any:
            """key == k, or false when they are of different kinds (a number never
            equals a string key, as at run time)."""
            kt = a.str_(k) if isinstance(k, str) else a.num(k)
            return key == kt if key.sort() == kt.sort() else a.boolv(False)

        strings = any(isinstance(v, str) for _, v in entries)
        if default is None:
            present = a.or_(*[is_key(k) for k, _ in entries]) if entries else a.boolv(False)
            side.append((f"{MISSING} from table {table}", a.implies(guard, present)))
            out: Any = a.string(f"{table}[?]") if strings else a.real(f"{table}[?]")
        else:
            out = default
        for k, v in reversed(entries):
            vt = a.str_(v) if isinstance(v, str) else a.num(v)
            if vt.sort() != out.sort():
                continue  # a value of another kind than the rest: check's expr-type
            out = a.ite(is_key(k), vt, out)
        return out

    def call(self, fn: str, xs: list[Any], side: list[Any], guard: Any) -> Any:
        a = self.a
        if fn == "num":
            return self.num(xs[0], side, guard)
        if fn in ("min", "max"):
            out = xs[0]
            for x in xs[1:]:
                out = a.ite(x < out, x, out) if fn == "min" else a.ite(x > out, x, out)
            return out
        if fn == "abs":
            return a.ite(xs[0] >= 0, xs[0], -xs[0])
        if fn == "sqrt":
            xs[0] = z3.simplify(xs[0])
        if fn == "sqrt" and z3.is_rational_value(xs[0]):
            v = xs[0].numerator_as_long() / xs[0].denominator_as_long()
            if v < 0:
                side.append(("sqrt of a negative number", a.implies(guard, False)))
                return a.real("sqrt")
            return a.num(math.sqrt(v))
        if fn == "sqrt":
            side.append(("sqrt of a negative number", a.implies(guard, xs[0] >= 0)))
            r, facts = a.sqrt(xs[0])
            self.hyps.append(a.implies(xs[0] >= 0, a.and_(*facts)))
            return r
        if fn == "pow":
            return self.pow(xs[0], xs[1], side, guard)
        raise ValueError(fn)

    def num(self, s: Any, side: list[Any], guard: Any) -> Any:
        """num(s) as the runtime computes it (czm/scalar.py): a number is itself; a string
        must spell a finite number, or the expression is undefined there. A string z3
        does not know is defined only where it matches NUMERIC (a conservative spelling
        of finite numbers: a string it rejects may still parse, never the reverse)."""
        a = self.a
        if not z3.is_string(s):
            return s
        if z3.is_string_value(s):
            text = s.as_string()
            try:
                value = float(text)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                side.append((f"num({text!r}): not a finite number", a.implies(guard, False)))
                return a.real("num")
            return a.num(value)
        side.append(("num(...) of a string that may not spell a number",
                     a.implies(guard, z3.InRe(s, NUMERIC))))
        return a.real("num")

    def pow(self, x: Any, y: Any, side: list[Any], guard: Any) -> Any:
        """pow(x, y) as math.pow computes it: undefined for 0 to a negative power, a
        negative base to a non-integer power, and a result too large for a float (here
        conservatively: |x| > 1 with y > 1, beyond |x| <= 10 and y <= 300). Its value
        is known where it is simple and bounded by true facts elsewhere."""
        a = self.a
        x, y = z3.simplify(x), z3.simplify(y)  # a constant, where the inputs are
        if z3.is_rational_value(x) and z3.is_rational_value(y):
            # both known (literals, or a concrete environment): what math.pow gives
            xf = x.numerator_as_long() / x.denominator_as_long()
            yf = y.numerator_as_long() / y.denominator_as_long()
            try:
                got = math.pow(xf, yf)
            except (OverflowError, ValueError):
                side.append(("pow: 0 to a negative power, a negative base to a fractional "
                             "power, or an overflow", a.implies(guard, False)))
                return a.real("pow")
            return a.num(got)
        ok = a.and_(a.not_(a.and_(x == 0, y < 0)), a.not_(a.and_(x < 0, a.not_(z3.IsInt(y)))),
                    a.or_(a.and_(x >= -1, x <= 1), y <= 1,
                          a.and_(x >= -10, x <= 10, y <= 300)))
        side.append(("pow: 0 to a negative power, a negative base to a fractional power, "
                     "or an overflow", a.implies(guard, ok)))
        if z3.is_rational_value(y) and y.denominator_as_long() == 1 and \
                -8 <= y.numerator_as_long() <= 8:
            n = y.numerator_as_long()
            out = a.num(1.0)
            for _ in range(abs(n)):
                out = out * x
            if n >= 0:
                return out
            inv = a.real("pow")  # x to a negative integer power: 1 / x^|n| (x != 0)
            self.hyps.append(a.implies(out != 0, inv * out == 1))
            return inv
        r = a.real("pow")
        self.hyps += [a.implies(y == 0, r == 1), a.implies(x == 1, r == 1),
                      a.implies(a.and_(x == 0, y > 0), r == 0),
                      a.implies(x > 0, r > 0),
                      a.implies(a.and_(x >= 0, x <= 1, y >= 0), r <= 1),
                      a.implies(a.and_(x >= 1, y >= 0), r >= 1),
                      a.implies(a.and_(x >= 1, y >= 0, y <= 1), r <= x)]
        return r

    def sum(self, var: str, body: E.Expr, c: _Ctx, side: list[Any], guard: Any) -> Any:
        a = self.a
        c.bound[var] = {}
        inner: list[Any] = []
        saved = list(self.hyps)
        b = self.ev(body, c, inner, guard)
        local = self.hyps[len(saved):]
        side.extend(inner)
        del c.bound[var]
        s = a.real(f"sum({var} in assignments)")
        # the body's facts (domains of a.goal keys, sqrt/pow facts) are true of fresh
        # variables: they stay, so the side conditions from inside the body can use them
        if self.p.prove(list(saved) + local, b >= 0, check_vacuity=False).verdict \
                is Verdict.PROVED:
            self.hyps = saved + local + [s >= 0]
        elif self.p.prove(list(saved) + local, b <= 0, check_vacuity=False).verdict \
                is Verdict.PROVED:
            self.hyps = saved + local + [s <= 0]
        else:
            self.hyps = saved + local
        c.shown[f"sum({var} in assignments: ...)"] = s
        return s

    # ---- obligations ---------------------------------------------------------------------
    def agent_vars(self, role: Role | None, c: _Ctx) -> None:
        a = self.a
        m = self.m
        names = list(m.capability_names) + list(m.attribute_index)
        for x in sorted(names):
            v = a.real(f"agent.{x}")
            c.agent[x] = v
            if role is None or x in role.requires or x in role.needs:
                c.shown[f"agent.{x}"] = v
            if x in m.capability_names:
                needed = role is not None and x in role.requires
                self.hyps.append(a.and_(v > 0, v <= 1) if needed else a.and_(v >= 0, v <= 1))
            else:
                kind = m.attribute_index[x].kind
                if kind == "quality":
                    self.hyps.append(a.and_(v >= 0, v <= 1))
                elif kind == "quantity":
                    self.hyps.append(v >= 0)

    def pmf_term(self, name: str, c: _Ctx, side: list[Any]) -> Any:
        pmf = self.m.pmf_index[name]
        inner = _Ctx(c.role, c.goals, dict(c.agent), {}, {}, {}, c.goal_vars, c.shown)
        for u in pmf.utilizes:
            if u in self.m.pmf_index:
                inner.pmf[u] = self.pmf_term(u, c, side)
        return self.ev(pmf.body, inner, side, self.a.boolv(True))

    def goodness_term(self, r: Role, goodness: E.Expr) -> tuple[_Ctx, list[Any], Any]:
        """The role's goodness as a term, in a fresh context: its agent's variables, its
        PMFs' values for the attributes they moderate, and the side conditions."""
        self.hyps = []
        c = _Ctx(r, list(r.achieves))
        self.agent_vars(r, c)
        side: list[Any] = []
        for u in r.uses:
            if u in self.m.pmf_index:
                t = self.pmf_term(u, c, side)
                c.pmf[u] = t
                c.agent[self.m.pmf_index[u].moderates] = t
        return c, side, self.ev(goodness, c, side, self.a.boolv(True))

    def role(self, r: Role) -> list[CzmObligation]:
        subject = f"role {r.name}"
        if r.goodness is None:
            return [CzmObligation(subject, "goodness in [0, 1]", Verdict.PROVED,
                                  "by construction: rcf (Eq. 3.1) is a geometric mean of "
                                  "scores in [0, 1]")]
        c, side, g = self.goodness_term(r, r.goodness)
        assumed = ("required capabilities in (0, 1], other scores in [0, 1]; attributes in "
                   "their declared ranges; used PMFs' values for the attributes they "
                   "moderate; goal keys within their domains")
        out = []
        defined = self.a.and_(*[f for _, f in side])
        res = self.p.prove(self.hyps, defined)
        out.append(self._ob(subject, "defined", res, c, side, assumed))
        rng = self.p.prove(self.hyps + [defined], self.a.and_(g >= 0, g <= 1))
        out.append(self._ob(subject, "goodness in [0, 1]", rng, c, [], assumed, g))
        return out

    def pmf(self, name: str) -> CzmObligation:
        self.hyps = []
        users = [r for r in self.m.roles if name in r.uses]
        goals = [g for r in users for g in r.achieves]
        c = _Ctx(users[0] if users else None, goals)
        self.agent_vars(None, c)
        side: list[Any] = []
        self.pmf_term(name, c, side)
        res = self.p.prove(self.hyps, self.a.and_(*[f for _, f in side]))
        return self._ob(f"pmf {name}", "defined", res, c, side,
                        "agent values in their declared ranges; goal keys within domains")

    def _ob(self, subject: str, check: str, res: Any, c: _Ctx, side: list[Any], assumed: str,
            value: Any = None) -> CzmObligation:
        detail = ""
        if res.verdict is Verdict.VIOLATED:
            shown = {n: eval_real(res.model, t) for n, t in c.shown.items()}
            why = [w for w, f in side if not _true(res.model, f)]
            if value is not None:
                shown["goodness"] = eval_real(res.model, value)
            detail = (f"{why[0]}: " if why else "") + ", ".join(f"{k} = {v}"
                                                               for k, v in shown.items())
        elif res.verdict is Verdict.UNKNOWN:
            detail = res.reason
        return CzmObligation(subject, check, res.verdict, detail, assumed)

    def run(self) -> list[CzmObligation]:
        out: list[CzmObligation] = []
        for r in self.m.roles:
            out.extend(self.role(r))
        for p in self.m.pmfs:
            out.append(self.pmf(p.name))
        return out


def _true(model: Any, f: Any) -> bool:
    from verifier.z3api import model_bool

    return model_bool(model, f)
