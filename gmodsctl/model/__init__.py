"""The typed, immutable model every phase after parsing works on.

Nothing downstream of :mod:`gmodsctl.parse` sees lark trees: only these dataclasses.
"""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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

_HOME = {**dict.fromkeys(("Binary", "Call", "Count", "Default", "Expr", "If", "Index", "Let",
                          "Neg", "Not", "Num", "Ref", "Str", "Sum"), "expr"),
         **dict.fromkeys(("Agent", "AgentType", "Attribute", "Gain", "Pmf", "Role", "Table"),
                         "org"),
         "NO_SPAN": "span", "Span": "span",
         **dict.fromkeys(("Model", "Param", "Precedes", "SpecGoal", "Trigger"), "spec")}


def __getattr__(name: str) -> Any:
    """Lazy re-exports: ``gmodsctl.model.span`` or ``.suggest`` alone (what ``check`` on
    an unchanged file needs) does not load every model class."""
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'gmodsctl.model' has no attribute '{name}'")
    import importlib

    return getattr(importlib.import_module(f"gmodsctl.model.{home}"), name)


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
