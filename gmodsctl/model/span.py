"""Source spans. Kept on every node but excluded from equality, so that
``print -> parse`` round trips compare meaning, not layout."""

from __future__ import annotations

from dataclasses import field
from typing import Any, NamedTuple


class Span(NamedTuple):
    """1-based line/column; ``end_col`` is exclusive (lark convention). A tuple: a
    10,000-goal model has 90,000 spans, and a tuple is made five times faster than a
    slotted dataclass (the reader at cold start; the language server when lines move)."""

    line: int
    col: int
    end_line: int
    end_col: int

    def to(self, other: Span) -> Span:
        """The span from the start of ``self`` to the end of ``other``."""
        return Span(self.line, self.col, other.end_line, other.end_col)


NO_SPAN = Span(0, 0, 0, 0)


def span_field() -> Any:
    """A dataclass field for a span that does not take part in ==, hash or repr."""
    return field(default=NO_SPAN, compare=False, hash=False, repr=False)


Meta = tuple[tuple[str, str], ...]
"""Annotations (``@label("...")``): metadata in source order, part of the model's value."""


def meta_get(meta: Meta, key: str) -> str | None:
    for k, v in meta:
        if k == key:
            return v
    return None
