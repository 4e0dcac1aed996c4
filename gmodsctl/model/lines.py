"""Read lines: where the language server's parser reads each piece of a document, so
that adding or removing a line moves no declaration (docs/editors.md, "Read lines").

The CLI reads a file once, and every span holds the line it is on. The language server
reads a document again after every edit; if a span held its line, a line added at the
top would change every declaration below it (10,000 goals: a copy of each). So its
parser gives each line a *read line* instead: a number of at least :data:`VIRTUAL`, in
the same order as the text's lines, with room between them, and reads every piece at its
lines' read lines. A line that did not change keeps its read line, and a piece whose
text did not change keeps its objects, wherever it now stands; a goal line that did
not change keeps its node and its spec goal, wherever the tree now puts it. Only the
version's :class:`LineMap` (one number per line) says where each stands.

Spans become lines again where they leave the server: diagnostics (their spans, their
fixes, and a message that names a line), the outline, the quick fixes. A real line is
always below :data:`VIRTUAL` (the server's size limit), so the two never mix up.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from typing import Any

from gmodsctl import _regex
from gmodsctl.model.span import Span

VIRTUAL = 1 << 32
"""The first read line. A document's real lines stay far below it (``LIVE_LIMIT``)."""

GAP = 1 << 32
"""Read lines between two text lines in a fresh layout (a piece that only the line
reader reads, such as a goal tree; the lines of any other piece are consecutive, and
the room is between pieces): the room for lines added between them."""

STEP = 1 << 20
"""The room a line added between two takes at most: typing downwards line after line
adds 4,096 lines at one place before the room there is shared out again."""


class LineMap:
    """One version's read lines: ``reads[i]`` is the read line of text line ``i + 1``
    (strictly increasing). Immutable once made (each version makes its own list)."""

    __slots__ = ("reads",)

    def __init__(self, reads: list[int]) -> None:
        self.reads = reads

    def line(self, n: int) -> int:
        """The text line of read line ``n`` (a text line, or 0, is itself)."""
        if n < VIRTUAL:
            return n
        reads = self.reads
        i = bisect_right(reads, n) - 1
        if i < 0:
            return n
        return i + 1 + (n - reads[i])

    def read_line(self, n: int) -> int:
        """The read line of text line ``n`` (the inverse of :meth:`line`)."""
        reads = self.reads
        if 0 < n <= len(reads):
            return reads[n - 1]
        return n

    def span(self, s: Span) -> Span:
        a, b = s[0], s[2]
        if a < VIRTUAL and b < VIRTUAL:
            return s
        la = self.line(a)
        return Span(la, s[1], la if b == a else self.line(b), s[3])

    def text(self, message: str) -> str:
        """A message that names a read line ("first at line N") names its text line
        (only a number that is one of the version's read lines: a number the message
        quotes from the text stays as it is)."""
        if "line" not in message:
            return message
        return _LINE_WORD.sub(self._named, message)

    def _named(self, m: re.Match[str]) -> str:
        n = int(m.group(2))
        reads = self.reads
        i = bisect_right(reads, n) - 1
        return m.group(1) + str(i + 1) if i >= 0 and reads[i] == n else m.group(0)


_LINE_WORD = _regex.compile(r"(\blines? )(\d{10,})")


def line_map(m: Any) -> LineMap | None:
    """The read lines of a model the language server's parser made (None: its spans
    hold text lines, as every other reader's do)."""
    d = getattr(m, "__dict__", None)
    return d.get("_lines") if d is not None else None


__all__ = ["GAP", "STEP", "VIRTUAL", "LineMap", "line_map"]
