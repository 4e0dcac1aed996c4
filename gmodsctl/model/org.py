"""The organization model: OMACS (§3.1) extended to CzM (§4.2, Defs. 4.1-4.14)."""

from __future__ import annotations

import math
from dataclasses import field
from typing import Literal

from gmodsctl._dataclass import dataclass
from gmodsctl.model.expr import Expr
from gmodsctl.model.span import Meta, Span, span_field

AttributeKind = Literal["quality", "quantity", "unbounded"]
Better = Literal["higher", "lower"]


@dataclass(frozen=True, slots=True)
class Named:
    """A capability or characteristic declaration: just a name."""

    name: str
    span: Span = span_field()
    meta: Meta = ()


@dataclass(frozen=True, slots=True)
class Attribute:
    """An attribute (§4.2): quality [0,1], quantity [0,inf) or unbounded; positive or
    negative scale (``higher``/``lower`` is better)."""

    name: str
    kind: AttributeKind = "unbounded"
    better: Better = "higher"
    span: Span = span_field()

    def in_range(self, v: float) -> bool:
        """Within the kind's range and a finite double (inf and NaN are no value)."""
        if not math.isfinite(v):
            return False
        if self.kind == "quality":
            return 0.0 <= v <= 1.0
        if self.kind == "quantity":
            return v >= 0.0
        return True


TableKey = str | float
TableValue = str | float


@dataclass(frozen=True, slots=True)
class Table:
    """A named lookup table that PMFs and goodness read (``table`` declaration)."""

    name: str
    entries: tuple[tuple[TableKey, TableValue], ...]
    span: Span = span_field()

    def lookup(self, key: TableKey) -> TableValue | None:
        for k, v in self.entries:
            if k == key:
                return v
        return None


@dataclass(frozen=True, slots=True)
class Pmf:
    """A performance moderator function (Def. 4.1) that ``moderates`` one attribute
    (Def. 4.3) and ``utilizes`` other PMFs (Def. 4.8)."""

    name: str
    moderates: str
    utilizes: tuple[str, ...]
    body: Expr
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Gain:
    """What an agent has after achieving a goal in this role (Table 2.2 *Gains*):
    ``gains sham = 1 when goal.area == "A3"``."""

    name: str
    value: float
    when: Expr | None = None
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Role:
    """A role: achieves (Def. 4.14), requires, needs (Def. 4.4), uses (Def. 4.5),
    contains (Def. 4.11) and an optional goodness expression (Def. 4.12)."""

    name: str
    achieves: tuple[str, ...] = ()
    requires: tuple[str, ...] = ()
    needs: tuple[str, ...] = ()
    uses: tuple[str, ...] = ()
    contains: tuple[tuple[str, float], ...] = ()
    goodness: Expr | None = None
    gains: tuple[Gain, ...] = ()
    span: Span = span_field()
    meta: Meta = ()
    name_spans: tuple[tuple[str, str, Span], ...] = field(default=(), compare=False,
                                                           repr=False)
    """(clause, name, span) of every name in achieves/requires/needs/uses: diagnostics
    point at the name, not at the role."""

    def span_of(self, clause: str, name: str) -> Span:
        for c, n, s in self.name_spans:
            if c == clause and n == name:
                return s
        return self.span


@dataclass(frozen=True, slots=True)
class AgentType:
    """A kind of agent with the capabilities it possesses and the attributes it has (Def.
    4.2-4.3)."""

    name: str
    possesses: tuple[tuple[str, float], ...] = ()
    has: tuple[tuple[str, float], ...] = ()
    span: Span = span_field()


@dataclass(frozen=True, slots=True)
class Agent:
    """An agent; ``possesses``/``has`` are its own values, layered over its type's."""

    name: str
    type: str | None = None
    possesses: tuple[tuple[str, float], ...] = ()
    has: tuple[tuple[str, float], ...] = ()
    span: Span = span_field()
    type_span: Span = span_field()
