"""What the readers build before the model is assembled (shared by the lark callbacks in
:mod:`gmodsctl.parse.gmods` and the fast reader in :mod:`gmodsctl.parse.fast`)."""

from __future__ import annotations

from dataclasses import dataclass

from gmodsctl.model.span import NO_SPAN, Meta, Span
from gmodsctl.model.spec import Param


@dataclass
class GoalNode:
    """A goal as written, before the tree is flattened (mutable scratch only)."""

    name: str
    params: tuple[Param, ...]
    decomposition: str | None
    body: list[GoalNode]
    span: Span
    body_span: Span = NO_SPAN
    meta: Meta = ()
