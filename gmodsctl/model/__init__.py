"""The typed, immutable model every phase after parsing works on.

Nothing downstream of :mod:`gmodsctl.parse` sees lark trees: only these dataclasses.
"""

from gmodsctl.model.expr import (
    Binary,
    Call,
    Count,
    Default,
    Expr,
    If,
    Index,
    Let,
    Neg,
    Not,
    Num,
    Ref,
    Str,
    Sum,
)
from gmodsctl.model.org import Agent, AgentType, Attribute, Gain, Pmf, Role, Table
from gmodsctl.model.span import NO_SPAN, Span
from gmodsctl.model.spec import Model, Param, Precedes, SpecGoal, Trigger

__all__ = [
    "NO_SPAN",
    "Agent",
    "AgentType",
    "Attribute",
    "Binary",
    "Call",
    "Count",
    "Default",
    "Expr",
    "Gain",
    "If",
    "Index",
    "Let",
    "Model",
    "Neg",
    "Not",
    "Num",
    "Param",
    "Pmf",
    "Precedes",
    "Ref",
    "Role",
    "Span",
    "SpecGoal",
    "Str",
    "Sum",
    "Table",
    "Trigger",
]
