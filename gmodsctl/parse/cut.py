"""Cutting ``.gmods`` text into top-level declarations (pieces), and re-cutting it
around an edit: what the parser and the symbol index read piece by piece."""

from __future__ import annotations

from bisect import bisect_right

from gmodsctl import _regex
from gmodsctl.parse.lexical import segments

_CHUNK_START = _regex.compile(r"(@|(goal|trigger|capability|attribute|characteristic|table|pmf|"
                          r"lemma|role|agenttype|agents?|property|title)\b)")


_LAST_SPLIT: list[tuple[str, list[tuple[int, str]] | None]] = []
"""The last text cut and its pieces: the language server's parser and index cut the same
version one after the other."""


def split_chunks(text: str) -> list[tuple[int, str]] | None:
    """The text cut before each line that starts, at column 0 and outside a block
    comment, a top-level declaration (its annotations stay with it): (first line, text)
    pieces whose concatenation is ``text``. None when there is nothing to cut. The
    result is shared with the next caller of the same text: do not change it."""
    if _LAST_SPLIT and _LAST_SPLIT[0][0] == text:
        return _LAST_SPLIT[0][1]
    got = _split_chunks(text)
    _LAST_SPLIT[:] = [(text, got)]
    return got


def _split_chunks(text: str) -> list[tuple[int, str]] | None:
    lines = text.split("\n")
    cuts = _cuts(lines)
    if len(cuts) < 2:
        return None
    return _pieces(lines, cuts, 1)


def _cuts(lines: list[str], top: bool = True) -> list[int]:
    """The indexes of the lines that start a piece (0 always). Before every cut no block
    comment is open and no annotation is pending, so cutting a text that starts at a cut
    gives the same cuts as cutting the whole (the incremental cut relies on it). ``top``:
    the first line is the text's first (the model line), not one that starts a piece."""
    cuts = [0]
    in_block = False
    only_annotations = False
    for i, line in enumerate(lines):
        starts = not in_block and (i > 0 or not top) and _CHUNK_START.match(line) is not None
        if starts and not only_annotations and i > 0:
            cuts.append(i)
        if not in_block and line.strip():
            code = line.lstrip()
            if not code.startswith("//"):
                only_annotations = code.startswith("@") and (starts or only_annotations)
        if "/*" in line or in_block:
            in_block = segments(line, in_block)[1]
    return cuts


def _pieces(lines: list[str], cuts: list[int], first_line: int) -> list[tuple[int, str]]:
    ends = [*cuts[1:], len(lines)]
    last = len(cuts) - 1
    return [(cuts[k] + first_line, "\n".join(lines[cuts[k]:ends[k]]) +
             ("\n" if k < last else "")) for k in range(len(cuts))]


def _common_prefix(a: str, b: str) -> int:
    """The length of the longest common prefix (a binary search of C comparisons)."""
    lo, hi = 0, min(len(a), len(b))
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if b.startswith(a[lo:mid], lo):
            lo = mid
        else:
            hi = mid - 1
    return lo


def _common_suffix(a: str, b: str, limit: int) -> int:
    lo, hi = 0, limit
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if b.startswith(a[len(a) - mid:len(a) - lo], len(b) - mid):
            lo = mid
        else:
            hi = mid - 1
    return lo


class Split:
    """One version's cut: its text, pieces and their character offsets (what the next
    version's cut starts from)."""

    __slots__ = ("chunks", "offsets", "text")

    def __init__(self, text: str, chunks: list[tuple[int, str]],
                 offsets: list[int] | None = None) -> None:
        self.text, self.chunks = text, chunks
        if offsets is None:
            offsets, at = [], 0
            for _, chunk in chunks:
                offsets.append(at)
                at += len(chunk)
        self.offsets = offsets

    def recut(self, text: str) -> Split | None:
        """The cut of ``text``, re-cutting only around what changed since this version:
        from the piece before the first changed character to the first unchanged piece
        after the last one, which must come out as a piece again (else the whole text is
        cut). Equal to ``_split_chunks(text)`` (property-tested)."""
        old, chunks, offsets = self.text, self.chunks, self.offsets
        if old == text:
            return self
        p = _common_prefix(old, text)
        s = _common_suffix(old, text, min(len(old), len(text)) - p)
        end_old = len(old) - s
        k0 = bisect_right(offsets, p) - 1
        k1 = bisect_right(offsets, end_old) - 1
        if k0 == k1:
            inside = self._inside(text, p, s, k0)
            if inside is not None:
                return inside
        a, b = max(k0 - 1, 0), k1 + 1
        delta = len(text) - len(old)
        dl = text.count("\n", p, len(text) - s) - old.count("\n", p, end_old)
        stop = offsets[b] + delta + len(chunks[b][1]) if b < len(chunks) else len(text)
        lines = text[offsets[a]:stop].split("\n")
        cuts = _cuts(lines, a == 0)
        first = chunks[a][0]
        if b < len(chunks):
            if cuts[-1] != chunks[b][0] + dl - first:
                whole = _split_chunks(text)
                return Split(text, whole) if whole is not None else None
            cuts.pop()
            region = _pieces(lines[:chunks[b][0] + dl - first], cuts, first)
            last_line, last_text = region[-1]
            region[-1] = (last_line, last_text + "\n")
            tail = chunks[b:] if dl == 0 else [(ln + dl, c) for ln, c in chunks[b:]]
            after = offsets[b:] if delta == 0 else [o + delta for o in offsets[b:]]
        else:
            region, tail, after = _pieces(lines, cuts, first), [], []
        got = chunks[:a] + region
        if len(got) + len(tail) < 2:
            return None
        at, here = offsets[a], offsets[:a]
        for _, piece in region:
            here.append(at)
            at += len(piece)
        return Split(text, got + tail, here + after)

    def _inside(self, text: str, p: int, s: int, k: int) -> Split | None:
        """The cut when the edit (``p`` to ``len - s``) lies within lines inside piece
        ``k``, after its first line, and neither the old lines nor the new ones could
        start or end a piece: no declaration keyword at column 0, no comment opened or
        closed, no annotation (nor any before them in the piece: an annotation's
        declaration after a new line would start a piece). The pieces are the old ones,
        that one's text replaced, the later ones moved. None: cut around it."""
        old, chunks, offsets = self.text, self.chunks, self.offsets
        start = old.rfind("\n", 0, p) + 1          # the first changed line's start
        if start <= offsets[k]:
            return None
        stop_old = old.find("\n", len(old) - s)
        stop_new = text.find("\n", len(text) - s)
        nxt = offsets[k + 1] if k + 1 < len(offsets) else None
        if (stop_old < 0) != (nxt is None) or (nxt is not None and stop_old >= nxt):
            return None
        rows_old = old[start:stop_old if stop_old >= 0 else len(old)]
        rows_new = text[start:stop_new if stop_new >= 0 else len(text)]
        for rows in (rows_old, rows_new):
            if "/*" in rows or "*/" in rows or "@" in rows or \
                    any(_CHUNK_START.match(r) for r in rows.split("\n")):
                return None
        if "@" in old[offsets[k]:start]:
            return None
        delta = len(text) - len(old)
        dl = rows_new.count("\n") - rows_old.count("\n")
        line_k = chunks[k][0]
        piece = text[offsets[k]:nxt + delta] if nxt is not None else text[offsets[k]:]
        tail = chunks[k + 1:] if dl == 0 else [(ln + dl, c) for ln, c in chunks[k + 1:]]
        after = offsets[k + 1:] if delta == 0 else [o + delta for o in offsets[k + 1:]]
        return Split(text, [*chunks[:k], (line_k, piece), *tail],
                     offsets[:k + 1] + after)


