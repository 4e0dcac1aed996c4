"""Read lines: where the language server's parser reads each piece of a document, so
that adding or removing a line moves no declaration (docs/editors.md, "Read lines").

The CLI reads a file once, and every span holds the line it is on. The language server
reads a document again after every edit; if a span held its line, a line added at the
top would change every declaration below it (10,000 goals: a copy of each). So its
parser reads each top-level piece at a *read line* instead: a number of at least
:data:`VIRTUAL`, in the same order as the text's lines, with room between pieces. A piece
whose text did not change keeps its read lines and its objects, wherever it now stands;
only the :class:`LineMap` of the version (a few numbers per piece) says where that is.

Spans become lines again where they leave the server: diagnostics (their spans, their
fixes, and a message that names a line), the outline, the quick fixes. A real line is
always below :data:`VIRTUAL` (the server's size limit), so the two never mix up.
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Any

from gmodsctl import _regex
from gmodsctl.model.span import Span

VIRTUAL = 1 << 32
"""The first read line. A document's real lines stay far below it (``LIVE_LIMIT``)."""

GAP = 1 << 32
"""Read lines per text line in a fresh layout: the room a piece may grow into, and the
room for pieces inserted between two (halved at most 32 times at one place before the
layout is made afresh)."""


class LineMap:
    """One version's read lines: piece ``i`` is read from ``starts[i]`` and stands from
    text line ``lines[i]``, for ``sizes[i]`` lines. Immutable once made."""

    __slots__ = ("lines", "sizes", "starts")

    def __init__(self, starts: list[int], lines: list[int], sizes: list[int]) -> None:
        self.starts, self.lines, self.sizes = starts, lines, sizes

    def line(self, n: int) -> int:
        """The text line of read line ``n`` (a text line, or 0, is itself)."""
        if n < VIRTUAL:
            return n
        i = bisect_right(self.starts, n) - 1
        if i < 0:
            return n
        return self.lines[i] + (n - self.starts[i])

    def read_line(self, n: int) -> int:
        """The read line of text line ``n`` (the inverse of :meth:`line`)."""
        i = bisect_right(self.lines, n) - 1
        if i < 0:
            return n
        return self.starts[i] + (n - self.lines[i])

    def span(self, s: Span) -> Span:
        a, b = s[0], s[2]
        if a < VIRTUAL and b < VIRTUAL:
            return s
        return Span(self.line(a), s[1], self.line(b), s[3])

    def text(self, message: str) -> str:
        """A message that names a read line ("first at line N") names its text line."""
        if "line" not in message:
            return message
        return _LINE_WORD.sub(lambda m: m.group(1) + str(self.line(int(m.group(2)))),
                              message)


_LINE_WORD = _regex.compile(r"(\blines? )(\d{10,})")


def line_map(m: Any) -> LineMap | None:
    """The read lines of a model the language server's parser made (None: its spans
    hold text lines, as every other reader's do)."""
    d = getattr(m, "__dict__", None)
    return d.get("_lines") if d is not None else None


__all__ = ["GAP", "VIRTUAL", "LineMap", "line_map"]
