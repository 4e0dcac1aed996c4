"""The read lines of a new version of a document (gmodsctl/model/lines.py): the lines
before and after an edit keep theirs, a line edited in place keeps its own, and lines
added get read lines in the room between their neighbours. With no room left there,
the read lines around it are shared out again over a window that doubles until it
holds enough room (the lines in it are then read again: a few pieces)."""

from __future__ import annotations

from gmodsctl.model.lines import GAP, STEP, VIRTUAL
from gmodsctl.parse.cut import _common_prefix, _common_suffix

DENSITY = 64
"""A window shared out again has at least this much room per line."""


def row_layout(old: str, new: str, reads: list[int]) -> tuple[list[int], int, int, bool]:
    """The read line of every line of ``new`` (``reads``: ``old``'s), and the lines
    ``[d0, d1)`` (0-based) whose read lines were shared out again (empty unless the room
    ran out): a piece with a line there is read again. Anywhere else a piece is the
    last version's when its text and the read lines of its first and last line are
    (the read lines a version adds are new numbers, so its lines between are too).
    Last: every line the edit changed, added or removed is blank, in both texts (every
    other line keeps its text and read line: each piece reads as it did)."""
    n_old = len(reads)
    if old == new:
        return list(reads), 0, 0, True
    p = _common_prefix(old, new)
    s = _common_suffix(old, new, min(len(old), len(new)) - p)
    a = new.count("\n", 0, p)                # lines wholly before the edit
    end_new, end_old = len(new) - s, len(old) - s
    c_new, c_old = new.count("\n", 0, end_new), old.count("\n", 0, end_old)
    if not ((end_new == 0 or new[end_new - 1] == "\n") and
            (end_old == 0 or old[end_old - 1] == "\n")):
        c_new, c_old = c_new + 1, c_old + 1  # the line the edit ends in changed too
    lift = max(a - c_new, a - c_old, 0)
    c_new, c_old = c_new + lift, c_old + lift
    m_new, m_old = c_new - a, c_old - a
    rs = new.rfind("\n", 0, p) + 1           # where line a starts, in both texts
    blank = _blank(old, rs, m_old) and _blank(new, rs, m_new)
    kept = min(m_new, m_old)
    mid = reads[a:a + kept]                  # lines edited in place keep their own
    lo = mid[-1] if mid else (reads[a - 1] if a else VIRTUAL - 1)
    hi = reads[c_old] if c_old < n_old else None
    q = m_new - kept
    if q:
        if hi is None:
            mid += range(lo + GAP, lo + GAP * (q + 1), GAP)
        elif hi - lo - 1 >= q:
            step = min((hi - lo) // (q + 1), STEP)
            mid += range(lo + step, lo + step * (q + 1), step)
        else:
            out = reads[:a] + [0] * m_new + reads[c_old:]
            return (*_spread(out, a, c_new), False)
    return reads[:a] + mid + reads[c_old:], 0, 0, blank


def _blank(text: str, start: int, n: int) -> bool:
    """The ``n`` lines of ``text`` from offset ``start`` are blank (few: the edit's)."""
    if n > 64:
        return False
    for _ in range(n):
        end = text.find("\n", start)
        row = text[start:end if end >= 0 else len(text)]
        if row.strip(" \t\r"):
            return False
        start = end + 1
    return True


def _spread(reads: list[int], i: int, j: int) -> tuple[list[int], int, int]:
    """The lines ``[i, j)`` given read lines afresh, over a window around them grown
    until its room is enough (the whole text at worst, with the end open)."""
    n = len(reads)
    w = max(j - i, 1)
    while True:
        a, b = max(i - w, 0), min(j + w, n)
        lo = reads[a - 1] if a else VIRTUAL - 1
        hi = reads[b] if b < n else None
        k = b - a
        if hi is None:
            reads[a:b] = range(lo + GAP, lo + GAP * (k + 1), GAP)
            return reads, a, b
        if hi - lo >= DENSITY * (k + 1):
            step = (hi - lo) // (k + 1)
            reads[a:b] = range(lo + step, lo + step * (k + 1), step)
            return reads, a, b
        w *= 2


__all__ = ["DENSITY", "row_layout"]
