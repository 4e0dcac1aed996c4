"""What the readers build before the model is assembled (shared by the lark callbacks in
:mod:`gmodsctl.parse.gmods` and the fast reader in :mod:`gmodsctl.parse.fast`)."""

from __future__ import annotations

from dataclasses import field
from typing import Any

from gmodsctl._dataclass import dataclass
from gmodsctl.model.span import NO_SPAN, Meta, Span
from gmodsctl.model.spec import Param


@dataclass(slots=True)
class GoalNode:
    """A goal as written, before the tree is flattened (never changed once built; slots:
    a 10,000-goal tree is alive while it is flattened, and the language server keeps it)."""

    name: str
    params: tuple[Param, ...]
    decomposition: str | None
    body: list[GoalNode]
    span: Span
    body_span: Span = NO_SPAN
    meta: Meta = ()


@dataclass
class Clause:
    """A clause as written (a role's ``achieves``, a goal's body, a characteristic list):
    its kind, items, span and the names' spans."""

    kind: str
    items: list[Any] = field(default_factory=list)
    span: Span = NO_SPAN
    name_spans: list[tuple[str, Span]] = field(default_factory=list)


MAX_AGENT_RANGE = 100_000
"""``agents a[LO..HI]`` declares at most this many agents (docs/language.md, Limits)."""
