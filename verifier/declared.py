"""Proofs of ``always forall x in S: Q`` (``never exists x in S: Q``; ``possible exists x in
S: Q`` shown impossible) from the declared domains and types of S's keys (issues 23, 26).

The engine checks every value where it enters a key with a domain or a type: at ``start``,
by every trigger and supervisor ``create`` (Function 5.11's copies included) and at every
copy Eq. 5.7 makes, refusing the operation otherwise (gmodsctl/runtime/engine.py,
``_check_domains``/``_check_created``/``_check_propagated``; seeded-bug tests in
tests/verifier/test_props.py). So "x.k is a value of k's declaration" is an invariant of
every reachable state, for any number of instances and any trace length, and a Q that
reads only x's declared keys and constants holds in every reachable state when it holds
for every combination of declared values - which z3 decides here. This covers models
without check errors (a key with no source, C5.1, would get an unchecked fresh value) and
the readings whose created values come from triggers and parents.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import z3

from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.model.spec import Param
from gmodsctl.semantics.readings import Semantics


def exact(x: float) -> Any:
    """A double as the real it is exactly (not its shortest decimal): comparisons of
    doubles are then comparisons of these reals, so a Q over the reals in a range holds
    for every double in it."""
    f = Fraction(x)
    return z3.RealVal(f"{f.numerator}/{f.denominator}")


DBL_MAX = exact(1.7976931348623157e308)


class _Outside(Exception):
    """Q reads something besides x's declared keys and constants."""


def applies(sem: Semantics) -> bool:
    """The readings under which every entering value is a trigger's, a parent's or a
    modification's, all of them checked."""
    return not (sem.fresh_on_create or sem.null_missing)


def proof(m: Model, prop: Property, sem: Semantics) -> str | None:
    """Why the property holds in every reachable state, or None when this argument does
    not apply (or does not suffice)."""
    body = prop.body
    if not applies(sem) or body is None or not isinstance(body, E.Quant) or \
            len(body.vars) != 1 or body.domain not in m.goal_index:
        return None
    # always forall: Q for every value; never exists / possible exists: Q for none (a
    # possible property is then impossible)
    want = {("always", "forall"): True, ("never", "exists"): False,
            ("possible", "exists"): False}.get((prop.kind, body.kind))
    if want is None:
        return None
    spec = m.goal(body.domain)
    enc = _Encoder(spec.params, body.vars[0])
    try:
        q = enc.term(body.body)
    except _Outside:
        return None
    if not enc.used:
        return None
    s = z3.Solver()
    s.set("timeout", 5000)
    s.add(*enc.facts)
    s.add(z3.Not(q) if want else q)
    if s.check() != z3.unsat:
        return None
    keys = ", ".join(f"{spec.name}.{k}" for k in sorted(enc.used))
    return (f"inductive: by the declared domain/type of {keys}, which every value "
            "entering it is checked against (start, triggers, create, Eq. 5.7's copies), "
            "for any number of instances and any trace length")


class _Encoder:
    def __init__(self, params: tuple[Param, ...], var: str) -> None:
        self.params = {p.name: p for p in params}
        self.var = var
        self.vars: dict[str, Any] = {}
        self.facts: list[Any] = []
        self.used: set[str] = set()

    def key(self, k: str) -> Any:
        p = self.params.get(k)
        if p is None or (p.type == "string" and p.domain is None):
            raise _Outside
        if k not in self.vars:
            self.used.add(k)
            if p.type == "bool":
                v: Any = z3.Bool(f"x.{k}")
            elif p.type == "string":
                v = z3.String(f"x.{k}")
                self.facts.append(z3.Or(*[v == z3.StringVal(d) for d in p.domain or ()]))
            else:
                v = z3.Real(f"x.{k}")
                self.facts += [v <= DBL_MAX, v >= -DBL_MAX]
                if p.range is not None:
                    self.facts += [v >= exact(p.range[0]), v <= exact(p.range[1])]
                if p.type == "int":
                    self.facts.append(z3.IsInt(v))
            self.vars[k] = v
        return self.vars[k]

    def term(self, e: E.Expr) -> Any:
        match e:
            case E.Ref(path=(v, k)) if v == self.var:
                return self.key(k)
            case E.Num(value=x):
                return exact(float(x))
            case E.Str(value=x):
                return z3.StringVal(x)
            case E.Not(operand=o):
                return z3.Not(self.boolean(o))
            case E.Neg(operand=o):
                return -self.term(o)
            case E.Binary(op="and", left=a, right=b):
                return z3.And(self.boolean(a), self.boolean(b))
            case E.Binary(op="or", left=a, right=b):
                return z3.Or(self.boolean(a), self.boolean(b))
            case E.Binary(op="=>", left=a, right=b):
                return z3.Implies(self.boolean(a), self.boolean(b))
            case E.Binary(op=op, left=a, right=b) if op in ("==", "!=", "<", "<=", ">",
                                                              ">="):
                # comparisons only: doubles compare exactly, but arithmetic rounds
                x, y = self.term(a), self.term(b)
                if x.sort() != y.sort():
                    if op in ("==", "!="):     # a value never equals one of another kind
                        return z3.BoolVal(op == "!=")
                    raise _Outside
                if z3.is_string(x) and op not in ("==", "!="):
                    raise _Outside
                return {"==": lambda: x == y, "!=": lambda: x != y, "<": lambda: x < y,
                        "<=": lambda: x <= y, ">": lambda: x > y, ">=": lambda: x >= y}[op]()
        raise _Outside

    def boolean(self, e: E.Expr) -> Any:
        t = self.term(e)
        if not z3.is_bool(t):
            raise _Outside
        return t
