"""Everything z3: the value algebra on z3 terms, real arithmetic for CzM expressions, and
one :class:`Prover` that owns the solver state (one context per process, push/pop).

The algebra partially evaluates: given Python booleans it returns Python booleans, so the
shared rules (:mod:`gmodsctl.semantics.rules`) run unchanged on a mix of concrete flags
and symbolic values (bounded model checking) or fully symbolic slots (induction).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import z3

from gmodsctl.semantics.algebra import Algebra

Term = Any  # a z3 expression (Value sort, Bool or Real)


class Verdict(StrEnum):
    PROVED = "proved"      # the negated obligation is unsatisfiable
    VIOLATED = "violated"  # z3 found a model of the negated obligation
    UNKNOWN = "unknown"    # timeout or incompleteness: never reported as proved
    VACUOUS = "vacuous"    # the hypotheses are contradictory: a failure, not a proof


class Z3Algebra:
    """:class:`gmodsctl.semantics.algebra.Algebra` on z3 terms (values of one
    uninterpreted sort: parameter values are compared only by equality)."""

    def __init__(self) -> None:
        self.Value = z3.DeclareSort("Value")
        self._n = 0
        self._consts: dict[str, Term] = {}

    # ---- fresh symbols -------------------------------------------------------------------
    def value(self, name: str) -> Term:
        self._n += 1
        return z3.Const(f"{name}#{self._n}", self.Value)

    def const(self, name: str) -> Term:
        """A named constant of the value sort (not renamed: one per name, made once - z3
        would return an equal term, 20 us slower, on every call)."""
        got = self._consts.get(name)
        if got is None:
            got = self._consts[name] = z3.Const(name, self.Value)
        return got

    def distinct(self, *xs: Term) -> Term:
        return z3.Distinct(*xs)

    def boolean(self, name: str) -> Term:
        self._n += 1
        return z3.Bool(f"{name}#{self._n}")

    # ---- the algebra ---------------------------------------------------------------------
    def lit(self, b: bool) -> bool:
        return b

    def and_(self, *xs: Any) -> Any:
        if any(x is False for x in xs):
            return False
        rest = [x for x in xs if x is not True]
        if not rest:
            return True
        return rest[0] if len(rest) == 1 else z3.And(*rest)

    def or_(self, *xs: Any) -> Any:
        if any(x is True for x in xs):
            return True
        rest = [x for x in xs if x is not False]
        if not rest:
            return False
        return rest[0] if len(rest) == 1 else z3.Or(*rest)

    def not_(self, x: Any) -> Any:
        return (not x) if isinstance(x, bool) else z3.Not(x)

    def implies(self, a: Any, b: Any) -> Any:
        return self.or_(self.not_(a), b)

    def iff(self, a: Any, b: Any) -> Any:
        if isinstance(a, bool) and isinstance(b, bool):
            return a == b
        if isinstance(a, bool):
            return b if a else self.not_(b)
        if isinstance(b, bool):
            return a if b else self.not_(a)
        return a == b

    def eq(self, a: Any, b: Any) -> Any:
        if a is None or b is None:
            return False
        if a is b:
            return True
        return a == b

    def ite(self, c: Any, a: Any, b: Any) -> Any:
        if c is True:
            return a
        if c is False:
            return b
        if a is None or b is None:
            raise ValueError("a symbolic choice between a value and no value")
        return z3.If(c, a, b)

    def ite_b(self, c: Any, a: Any, b: Any) -> Any:
        if c is True:
            return a
        if c is False:
            return b
        if isinstance(a, bool) and isinstance(b, bool):
            return c if a and not b else self.not_(c) if b and not a else a
        return z3.If(c, a if not isinstance(a, bool) else z3.BoolVal(a),
                     b if not isinstance(b, bool) else z3.BoolVal(b))


def to_bool(x: Any) -> Term:
    return z3.BoolVal(x) if isinstance(x, bool) else x


@dataclass
class Outcome:
    verdict: Verdict
    model: Any = None
    seconds: float = 0.0
    reason: str = ""


class Prover:
    """Owns the solver. ``check(hypotheses, goal)`` decides whether the hypotheses imply
    the goal, after checking that the hypotheses are satisfiable (vacuity)."""

    def __init__(self, timeout_ms: int = 10_000) -> None:
        self.timeout_ms = timeout_ms
        self.solver = z3.Solver()
        self.solver.set("timeout", timeout_ms)
        self.queries = 0

    def _check(self, *fs: Term) -> tuple[Any, Any]:
        self.queries += 1
        self.solver.push()
        try:
            for f in fs:
                self.solver.add(to_bool(f))
            r = self.solver.check()
            model = self.solver.model() if r == z3.sat else None
            reason = self.solver.reason_unknown() if r == z3.unknown else ""
        finally:
            self.solver.pop()
        return (r, model) if r != z3.unknown else (r, reason)

    def satisfiable(self, *fs: Term) -> Outcome:
        t0 = time.perf_counter()
        r, extra = self._check(*fs)
        dt = time.perf_counter() - t0
        if r == z3.sat:
            return Outcome(Verdict.VIOLATED, extra, dt)
        if r == z3.unsat:
            return Outcome(Verdict.PROVED, None, dt)
        return Outcome(Verdict.UNKNOWN, None, dt, str(extra))

    def prove(self, hypotheses: list[Term], goal: Term, check_vacuity: bool = True) -> Outcome:
        t0 = time.perf_counter()
        if check_vacuity:
            r, extra = self._check(*hypotheses)
            if r == z3.unsat:
                return Outcome(Verdict.VACUOUS, None, time.perf_counter() - t0,
                               "the hypotheses are contradictory")
            if r == z3.unknown:
                return Outcome(Verdict.UNKNOWN, None, time.perf_counter() - t0, str(extra))
        if goal is True:
            return Outcome(Verdict.PROVED, None, time.perf_counter() - t0)
        r, extra = self._check(*hypotheses, z3.Not(to_bool(goal)))
        dt = time.perf_counter() - t0
        if r == z3.unsat:
            return Outcome(Verdict.PROVED, None, dt)
        if r == z3.sat:
            return Outcome(Verdict.VIOLATED, extra, dt)
        return Outcome(Verdict.UNKNOWN, None, dt, str(extra))


def model_bool(model: Any, term: Any) -> bool:
    if isinstance(term, bool):
        return term
    return bool(z3.is_true(model.eval(term, model_completion=True)))


def value_names(model: Any, terms: list[Any],
                named: dict[str, Any] | None = None) -> dict[int, str]:
    """Name the values z3 chose ``v1``, ``v2``, ... in order of first appearance; equal
    values get equal names; a value equal to a named constant (a domain string) gets that
    name. Keys are positions in ``terms``."""
    classes: list[Any] = []
    out: dict[int, str] = {}
    fixed = [(n, model.eval(c, model_completion=True)) for n, c in (named or {}).items()]
    for i, t in enumerate(terms):
        if t is None:
            continue
        v = model.eval(t, model_completion=True)
        hit = next((n for n, c in fixed if z3.eq(c, v)), None)
        if hit is not None:
            out[i] = hit
            continue
        for n, c in enumerate(classes):
            if z3.eq(c, v):
                out[i] = f"v{n + 1}"
                break
        else:
            classes.append(v)
            out[i] = f"v{len(classes)}"
    return out


def canonical_names(prover: Prover, query: list[Any], terms: list[Any],
                    named: dict[str, Any] | None = None) -> dict[int, str]:
    """Names for ``terms`` in a model of ``query`` that depend only on satisfiability:
    each term in turn takes the first of an earlier term's value (``v1``, ``v2``, ...),
    then a named constant (a domain string, in name order), that the query still allows
    with the names already fixed, else a new value. Keys are positions in ``terms``.
    (z3's own model is a valid choice too, but which one it makes depends on the solver's
    history: a counterexample found in another process would print other values.)"""
    fixed = list(query)
    classes: list[Any] = []
    consts = sorted((named or {}).items())
    out: dict[int, str] = {}
    for i, t in enumerate(terms):
        if t is None:
            continue
        cands = [(f"v{j + 1}", c) for j, c in enumerate(classes)] + consts
        for name, c in cands:
            if prover.satisfiable(*fixed, t == c).verdict is Verdict.VIOLATED:
                fixed.append(t == c)
                out[i] = name
                break
        else:
            fixed.extend(t != c for _, c in cands)
            classes.append(t)
            out[i] = f"v{len(classes)}"
    return out


class Arith:
    """Real arithmetic, strings and booleans for the CzM expression evaluator."""

    def __init__(self) -> None:
        self._n = 0

    def real(self, name: str) -> Term:
        self._n += 1
        return z3.Real(f"{name}#{self._n}")

    def string(self, name: str) -> Term:
        self._n += 1
        return z3.String(f"{name}#{self._n}")

    def num(self, v: float) -> Term:
        return z3.RealVal(repr(float(v)))

    def str_(self, s: str) -> Term:
        return z3.StringVal(s)

    def boolv(self, b: bool) -> Term:
        return z3.BoolVal(b)

    def and_(self, *xs: Term) -> Term:
        return z3.And(*[to_bool(x) for x in xs]) if xs else z3.BoolVal(True)

    def or_(self, *xs: Term) -> Term:
        return z3.Or(*[to_bool(x) for x in xs]) if xs else z3.BoolVal(False)

    def not_(self, x: Term) -> Term:
        return z3.Not(to_bool(x))

    def implies(self, a: Term, b: Term) -> Term:
        return z3.Implies(to_bool(a), to_bool(b))

    def ite(self, c: Term, a: Term, b: Term) -> Term:
        return z3.If(to_bool(c), a, b)

    def binop(self, op: str, a: Term, b: Term) -> Term:
        return {"+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b,
                "/": lambda: a / b, "==": lambda: a == b, "!=": lambda: a != b,
                "<": lambda: a < b, "<=": lambda: a <= b, ">": lambda: a > b,
                ">=": lambda: a >= b}[op]()

    def sqrt(self, x: Term) -> Term:
        r = self.real("sqrt")
        return r, [r >= 0, r * r == x]

    def is_string(self, x: Term) -> bool:
        return bool(z3.is_string(x))

    def is_bool(self, x: Term) -> bool:
        return bool(z3.is_bool(x))


def eval_real(model: Any, term: Term) -> str:
    v = model.eval(term, model_completion=True)
    if z3.is_rational_value(v):
        from fractions import Fraction
        try:
            f = float(Fraction(v.numerator_as_long(), v.denominator_as_long()))
        except OverflowError:   # beyond the doubles (an IEEE counterexample's real)
            return str(v.as_decimal(6))
        return f"{f:.6g}"
    if z3.is_string_value(v):
        return repr(v.as_string())
    if z3.is_algebraic_value(v):
        return str(v.approx(6).as_decimal(6))
    return str(v)


def version() -> str:
    return str(z3.get_version_string())


def _conforms(a: Z3Algebra) -> Algebra[Term, Any]:
    """Static check only: the z3 algebra is an Algebra, as PyAlgebra is (mypy)."""
    return a
