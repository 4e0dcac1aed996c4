"""A small value algebra: booleans and parameter values, with equality and if-then-else.

Parameter values are compared only by equality (Defs. 5.3, 5.6), so this is all the
semantics needs. ``PyAlgebra`` computes; the z3 algebra (``verifier.z3api.Z3Algebra``)
builds terms.
"""

from __future__ import annotations

from typing import Generic, Protocol, TypeVar

V = TypeVar("V")
B = TypeVar("B")


class Algebra(Protocol, Generic[V, B]):
    def lit(self, b: bool) -> B: ...
    def and_(self, *xs: B) -> B: ...
    def or_(self, *xs: B) -> B: ...
    def not_(self, x: B) -> B: ...
    def implies(self, a: B, b: B) -> B: ...
    def iff(self, a: B, b: B) -> B: ...
    def eq(self, a: V, b: V) -> B: ...
    def ite(self, c: B, a: V, b: V) -> V: ...
    def ite_b(self, c: B, a: B, b: B) -> B: ...


Value = str | None
"""A Python parameter value; ``None`` stands for 'no value' (a key the goal lacks)."""


class PyAlgebra:
    """Evaluates the rules on Python values (the interpreter)."""

    def lit(self, b: bool) -> bool:
        return b

    def and_(self, *xs: bool) -> bool:
        return all(xs)

    def or_(self, *xs: bool) -> bool:
        return any(xs)

    def not_(self, x: bool) -> bool:
        return not x

    def implies(self, a: bool, b: bool) -> bool:
        return (not a) or b

    def iff(self, a: bool, b: bool) -> bool:
        return a == b

    def eq(self, a: Value, b: Value) -> bool:
        return a is not None and a == b

    def ite(self, c: bool, a: Value, b: Value) -> Value:
        return a if c else b

    def ite_b(self, c: bool, a: bool, b: bool) -> bool:
        return a if c else b


PY = PyAlgebra()


def _conforms(a: PyAlgebra) -> Algebra[Value, bool]:
    """Static check only: the Python algebra is an Algebra (mypy)."""
    return a
