"""Parsing ``.gmods`` text into a :class:`Model`: cut into top-level declarations, each
read by the fast readers (:mod:`gmodsctl.parse.fast`) or by the grammar's callbacks
(:mod:`gmodsctl.parse.lark_build`: lark's LALR parser with an embedded transformer, so no
parse tree is ever built), then assembled. lark is imported only when a declaration
needs it."""

from __future__ import annotations

import gc
from bisect import bisect_left, bisect_right
from collections.abc import Callable, Iterable, Sequence
from itertools import accumulate
from pathlib import Path
from typing import Any

from gmodsctl._dataclass import maker
from gmodsctl.model import expr as E
from gmodsctl.model.lines import GAP, VIRTUAL, LineMap, line_map
from gmodsctl.model.org import Agent, AgentType, Attribute, Named, Pmf, Role, Table
from gmodsctl.model.prop import Property
from gmodsctl.model.spec import Model, Param, Precedes, SpecGoal, Trigger
from gmodsctl.parse.cut import _LAST_SPLIT, Split, split_chunks
from gmodsctl.parse.errors import ParseFailure, TooDeep
from gmodsctl.parse.literals import number, unquote
from gmodsctl.parse.nodes import Clause as _Clause
from gmodsctl.parse.nodes import GoalNode as _GoalNode

__all__ = ["IncrementalParser", "bare_chunk_parser", "bare_parser", "number",
           "parse_model", "parse_model_file", "split_chunks", "text_lines", "unquote"]

Leaves = dict[int, tuple[_GoalNode, str | None, SpecGoal]]
"""A leaf goal node's spec goal, by node, with the parent it was made under."""
Inner = dict[tuple[str, str | None], SpecGoal]
"""An inner goal's spec goal, by name and parent (reused when every field is as it was,
so that an edit in a tree changes only the spec goals it edits: the checkers' delta)."""


def same_params(a: tuple[Param, ...], b: tuple[Param, ...]) -> bool:
    """The same parameters at the same places (== on a Param skips its span)."""
    return a is b or (a == b and all(x.span == y.span for x, y in zip(a, b, strict=True)))


MAX_GOAL_DEPTH = 256
MAX_EXPR_DEPTH = 256
"""Nesting limits: deeper input gets a ``nesting`` diagnostic instead of a crash in a
recursive phase downstream (printer, evaluators)."""




def parse_model(text: str) -> Model:
    """Parse ``.gmods`` text; raise :class:`ParseFailure` with a span on bad input.
    Declarations are read one by one, by the fast reader where it applies
    (:mod:`gmodsctl.parse.fast`: goal trees, triggers, precedes) and by lark otherwise;
    when any declaration does not parse, the whole text goes to lark, so an error is
    reported as the grammar sees it."""
    was_enabled = gc.isenabled()
    gc.disable()  # the parse allocates only acyclic objects; collections would be wasted work
    try:
        statements = _read_chunks(text, {}, {})
        model = _assemble(statements) if statements is not None else None
    finally:
        if was_enabled:
            gc.enable()
    if model is None:
        return _parse_whole(text)
    _check_expression_depth(model)
    return model


def _read_chunks(text: str, old: dict[tuple[int, str], list[Any]],
                 memo: dict[tuple[int, str], list[Any]], symbols: bool = False,
                 chunks: list[tuple[int, str]] | None = None,
                 moved: Callable[[int, str], list[Any] | None] | None = None
                 ) -> list[Any] | None:
    """The statements of every top-level declaration (reused from ``old`` when the same
    text stands at the same line, or from ``moved`` when it stood at another; every
    piece read is put in ``memo``), or None when there is nothing to cut or some piece
    does not parse. ``symbols``: also keep the symbols of what the line reader reads,
    for the index (the language server)."""
    from gmodsctl.parse import fast

    if chunks is None:
        chunks = split_chunks(text)
    if chunks is None:
        return None
    if symbols:
        fast.next_version()
    read = fast.read_with_symbols if symbols else fast.read
    statements: list[Any] = []
    for i, (line, chunk) in enumerate(chunks):
        got: Any = old.get((line, chunk))
        if got is None and moved is not None and i > 0:
            got = moved(line, chunk)
        if got is None:
            got = read(chunk, line, i == 0)
        if got is None:
            from gmodsctl.parse import lark_build

            got = lark_build.parse_chunk(chunk, line, i == 0)
            if got is None:
                return None
        memo[(line, chunk)] = got
        statements.extend(got)
    if symbols:     # what the index has not taken yet, of the pieces still in the text
        kept = fast.READ_SYMBOLS
        fast.READ_SYMBOLS = {k: v for k in memo if (v := kept.get(k)) is not None}
    return statements


def _parse_whole(text: str) -> Model:
    """The whole text through lark in one parse (what every error message comes from)."""
    from gmodsctl.parse import lark_build

    was_enabled = gc.isenabled()
    gc.disable()
    try:
        statements = lark_build.parse_statements(text)
    finally:
        if was_enabled:
            gc.enable()
    model = _assemble(statements)
    _check_expression_depth(model)
    return model



class IncrementalParser:
    """``parse_model`` that remembers the parsed top-level declarations of the previous
    text: an editor re-parses only what an edit touched (``gmodsctl lsp``). The result
    equals ``parse_model``'s, spans included (property-tested); when any piece does not
    parse, the whole text is parsed again so that the error is exactly the CLI's."""

    def __init__(self) -> None:
        self._memo: dict[tuple[int, str], list[Any]] = {}
        self._flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] = {}
        self._leaves: Leaves = {}
        self._split: Split | None = None
        self._depth_checked: dict[int, E.Expr] = {}
        self._inner: Inner = {}
        self._model: Model | None = None
        self._lines: LineMap | None = None
        """The last version's read lines (gmodsctl/model/lines.py)."""
        self._ends: dict[tuple[int, str], int] = {}
        """The read line of each memo piece's last line."""
        self._failed: tuple[int, tuple[int, list[int]] | None, Sequence[int]] | None = None
        """The piece the last read could not read (its error is the text's first), where
        the line reader gave up in it (``fast.FAILED``), and the read lines it used."""
        self._same_as: dict[tuple[int, str], tuple[int, str]] = {}
        self._found: ParseFailure | None = None
        """The failing piece's error, when found before lark read the piece."""

    def cut(self, text: str) -> list[tuple[int, str]] | None:
        """The text's pieces, re-cut from the last version's around the edit (shared
        with the index through ``split_chunks``)."""
        if self._split is None:
            chunks = split_chunks(text)
            self._split = Split(text, chunks) if chunks is not None else None
            return chunks
        self._split = self._split.recut(text)
        chunks = self._split.chunks if self._split is not None else None
        _LAST_SPLIT[:] = [(text, chunks)]
        return chunks

    def parse(self, text: str) -> Model:
        """The model of ``text``, its pieces read at read lines (gmodsctl/model/lines.py:
        its spans are mapped to text lines by the LineMap in ``line_map(model)``)."""
        patched = self._patch(text)
        if patched is None:
            patched = self._patch_piece(text)
        if patched is not None:
            return patched
        try:
            got = self._parse(text)
        except ParseFailure as err:   # a limit: at a read line; the text's, as the CLI
            lm = self._lines
            self._lines, self._memo = None, {}      # the next version is read afresh
            if lm is None:
                raise
            raise type(err)(lm.text(err.message), lm.span(err.span),
                            lm.text(err.hint) if err.hint else err.hint) from None
        if isinstance(got, ParseFailure):   # a syntax error, raised here (no chain) and
            try:                           # not held by this frame (no reference cycle)
                raise got
            finally:
                del got
        return got

    def _parse(self, text: str) -> Model | ParseFailure:
        memo: dict[tuple[int, str], list[Any]] = {}
        flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] = {}
        from gmodsctl.parse.layout import row_layout

        was_enabled = gc.isenabled()
        gc.disable()      # the model's objects are acyclic: assembling them too
        old_split, old_lines = self._split, self._lines
        statements: list[Any] | None = None
        model: Model | None = None
        leaves: Leaves = {}
        inner: Inner = {}
        try:
            chunks = self.cut(text)
            if chunks is not None:
                if old_split is not None and old_lines is not None:
                    reads, d0, d1, blank = row_layout(old_split.text, text,
                                                      old_lines.reads)
                    self._lines = LineMap(reads)    # (filled in as the pieces are read)
                    statements = self._read(chunks, reads, (d0, d1), memo,
                                            old_split.chunks if blank else None, text)
                else:
                    reads = []
                    self._lines = LineMap(reads)
                    statements = self._read(chunks, reads, None, memo)
                model = _assemble(statements, self._flat, flat,
                                  (self._leaves, leaves, (self._inner, inner))) \
                    if statements is not None else None
        finally:
            if was_enabled:
                gc.enable()
        if statements is None or model is None:
            if chunks is not None and self._failed is not None and old_lines is not None:
                failure = self._found or _tail_failure(text, chunks, *self._failed)
                if failure is not None:
                    from gmodsctl.parse import fast

                    # while typing: the next version is read against the last good one
                    self._split, self._lines = old_split, old_lines
                    fast.SAME_AS = self._same_as
                    return failure
            self._memo = {}
            self._flat = {}
            self._lines = None
            return _parse_whole(text)
        self._memo = memo
        self._flat = flat
        if leaves:                  # a version that flattened no tree keeps the older ones
            self._leaves = leaves
            self._inner = inner
        try:
            _check_expression_depth(model, self._depth_checked)
        except TooDeep:
            self._depth_checked.clear()
            raise
        if self._model is not None:
            model.adopt(self._model)
        model.__dict__["_lines"] = self._lines
        self._model = model
        return model

    def _read(self, chunks: list[tuple[int, str]], reads: list[int],
              dirty: tuple[int, int] | None, memo: dict[tuple[int, str], list[Any]],
              blank: list[tuple[int, str]] | None = None, text: str | None = None
              ) -> list[Any] | None:
        """Every piece's statements: the last version's when the piece's text and the
        read lines of its first and last line are as they were, else read at its lines'
        read lines (a piece only the line reader reads takes them as they are; any other
        needs them consecutive, and its lines get consecutive ones in their own room).
        ``dirty``: lines whose read lines were shared out again (``row_layout``: their
        pieces are read again); None: a fresh layout, made here (``reads`` is filled).
        ``blank``: the last version's pieces, when the edit only added or removed blank
        lines: a piece whose text differs is the last one's at the same place, read as
        it was (every other line kept its text and read line), not read again. Each
        piece goes in ``memo`` by its first line's read line and its text."""
        from gmodsctl.parse import fast

        fast.next_version()
        self._failed = None
        self._found = None
        same_as, fast.SAME_AS = fast.SAME_AS, {}
        self._same_as = same_as
        statements: list[Any] = []
        old, old_ends = self._memo, self._ends
        if blank is not None and len(blank) != len(chunks):
            blank = None
        ends: dict[tuple[int, str], int] = {}
        last = len(chunks) - 1
        n_rows = len(reads) if dirty is not None else \
            chunks[-1][0] + chunks[-1][1].count("\n")
        d0, d1 = dirty if dirty is not None else (0, 0)
        for i, (line, chunk) in enumerate(chunks):
            r0 = line - 1
            r1 = chunks[i + 1][0] - 1 if i < last else n_rows
            got: Any = None
            if dirty is None:
                start = (reads[-1] if reads else VIRTUAL) + GAP   # room before line 1 too
                rows: Sequence[int] = range(start, start + GAP * (r1 - r0), GAP)
                reads.extend(rows)      # (a limit met in the piece is placed by them)
            else:
                key = (reads[r0], chunk)
                end = reads[r1 - 1]
                if (r1 <= d0 or r0 >= d1) and old_ends.get(key) == end:
                    got = old.get(key)
                    if got is not None:         # (the commonest case: nothing to do)
                        memo[key] = got
                        ends[key] = end
                        statements.extend(got)
                        if same_as and key in same_as:
                            fast.SAME_AS[key] = same_as[key]
                        continue
                elif blank is not None and blank[i][1] != chunk:
                    was = (reads[r0], blank[i][1])   # blank lines added or removed in it
                    got = old.get(was)
                    if got is not None:
                        fast.SAME_AS[key] = same_as.get(was, was)
                rows = reads[r0:r1]
            if got is None:
                fast.FAILED[0] = None
                found: list[Any] = []

                def doomed(at: Sequence[int], i: int = i, chunk: str = chunk,
                           found: list[Any] = found) -> bool:
                    """A goal line the line reader gave up on: its error, from the
                    goals open there, is the piece's (no other reader, and no lark over
                    all of a large tree)."""
                    gave_up = fast.FAILED[0]
                    if i == 0 or text is None or gave_up is None:
                        return False
                    got = _first_failure(text, chunks, i, _blanked(chunk, gave_up, at),
                                         once=True)
                    if got is not None:
                        found[:] = [got, gave_up]
                    return got is not None

                got, rows = _read_fast(chunk, rows, i == 0, doomed)
                if got is None and not found:
                    from gmodsctl.parse import lark_build

                    gave_up = fast.FAILED[0]
                    got = lark_build.parse_chunk(chunk, rows[0], i == 0)
                if got is None:
                    self._failed = (i, found[1] if found else gave_up, rows)
                    self._found = found[0] if found else None
                    fast.GOAL_LINES[1] = {}     # the goal lines read before it gave up
                    return None                 # must not stand for the last good version
                if rows[-1] != reads[r1 - 1]:
                    reads[r0:r1] = rows
            memo[(rows[0], chunk)] = got
            ends[(rows[0], chunk)] = rows[-1]
            statements.extend(got)
        kept = fast.READ_SYMBOLS       # what the index has not taken, of these pieces
        fast.READ_SYMBOLS = {k: v for k in memo if (v := kept.get(k)) is not None}
        self._ends = ends
        return statements

    def _patch(self, text: str) -> Model | None:
        """The last version with one leaf goal line's text changed (gmodsctl/parse/
        patch.py): the line read alone, the path from its root to it rebuilt, the spec
        goal replaced in place. None when the edit is anything else."""
        from dataclasses import replace

        from gmodsctl.parse import fast, patch

        sp, model, lm = self._split, self._model, self._lines
        if sp is None or model is None or lm is None:
            return None
        edit = patch.line_edit(sp.text, text, sp.offsets)
        if edit is None:
            return None
        line_k, chunk = sp.chunks[edit.piece]
        at_k = lm.read_line(line_k)         # the piece's read line
        line = lm.read_line(edit.line)      # the edited line's
        stmts = self._memo.get((at_k, chunk))
        if stmts is None:
            return None
        path = patch.path_to(stmts, line)
        if path is None:
            return None
        old_leaf, old_root = path[-1], path[0]
        kept = self._leaves.get(id(old_leaf))
        flat = self._flat.get(id(old_root))
        if kept is None or kept[0] is not old_leaf or flat is None or flat[0] is not old_root:
            return None
        old_goal = kept[2]
        got = fast.read(edit.new, line, False)
        if got is None:
            from gmodsctl.parse import lark_build

            got = lark_build.parse_chunk(edit.new, line, False)
        if got is None or len(got) != 1 or not isinstance(got[0], _GoalNode):
            return None
        leaf = got[0]
        goal = patch.leaf_goal(old_goal, leaf)
        goals = model.goals
        i = bisect_left(goals, line, key=lambda g: g.span.line)
        j = bisect_left(flat[1], line, key=lambda g: g.span.line)
        if i >= len(goals) or goals[i] is not old_goal or j >= len(flat[1]) or \
                flat[1][j] is not old_goal:
            return None
        root = patch.rebuilt(path, leaf)
        at = edit.start - sp.offsets[edit.piece]
        new_chunk = chunk[:at] + edit.new + chunk[at + len(edit.old):]
        delta = len(text) - len(sp.text)
        chunks = list(sp.chunks)
        chunks[edit.piece] = (line_k, new_chunk)
        offsets = sp.offsets[:edit.piece + 1] + [o + delta for o in
                                                 sp.offsets[edit.piece + 1:]]
        self._split = Split(text, chunks, offsets)
        _LAST_SPLIT[:] = [(text, chunks)]
        del self._memo[(at_k, chunk)]
        self._memo[(at_k, new_chunk)] = [root if st is old_root else st for st in stmts]
        self._ends[(at_k, new_chunk)] = self._ends.pop((at_k, chunk), 0)
        del self._flat[id(old_root)]
        self._flat[id(root)] = (root, [*flat[1][:j], goal, *flat[1][j + 1:]])
        del self._leaves[id(old_leaf)]
        self._leaves[id(leaf)] = (leaf, old_goal.parent, goal)
        new = replace(model, goals=(*goals[:i], goal, *goals[i + 1:]))
        new.adopt(model)
        new.__dict__["_lines"] = self._lines
        self._model = new
        return new


    def _patch_piece(self, text: str) -> Model | None:
        """The last version with one one-line declaration outside the goal tree edited in
        place (a role, a trigger, a capability line: the cut and every other piece
        unchanged): that piece read alone by the fast reader into statements of the same
        kinds, and the model's items replaced by them. The ordinary way looks every
        piece of the text up and assembles the model again (15 ms at 10,000 goals for a
        role edit). None for any other edit."""
        from dataclasses import replace

        from gmodsctl.parse import fast
        from gmodsctl.parse.cut import _common_prefix, _common_suffix

        sp, model, lm = self._split, self._model, self._lines
        if sp is None or model is None or lm is None or sp.text == text:
            return None
        old = sp.text
        p = _common_prefix(old, text)
        sfx = _common_suffix(old, text, min(len(old), len(text)) - p)
        if "\n" in old[p:len(old) - sfx] or "\n" in text[p:len(text) - sfx]:
            return None                     # more than one line changed
        k = bisect_right(sp.offsets, p) - 1
        if k <= 0 or k >= len(sp.chunks):
            return None
        line, chunk = sp.chunks[k]
        if chunk.count("\n") > 1 or "/*" in chunk or "*/" in chunk:
            return None
        cut = sp.recut(text)
        if cut is None or len(cut.chunks) != len(sp.chunks) or cut.chunks[k][0] != line or \
                cut.chunks[:k] != sp.chunks[:k] or cut.chunks[k + 1:] != sp.chunks[k + 1:]:
            return None                     # the cut moved
        new_chunk = cut.chunks[k][1]
        if new_chunk.count("\n") != chunk.count("\n") or "/*" in new_chunk:
            return None
        at = lm.read_line(line)
        key = (at, chunk)
        stmts = self._memo.get(key)
        if stmts is None or key not in self._ends:    # (one line: at the end of the text
            return None                               # its piece also holds the last, empty one)
        fast.next_version()
        got = fast.read_with_symbols(new_chunk, at, False)
        if got is None or len(got) != len(stmts):
            fast.READ_SYMBOLS.pop((at, new_chunk), None)
            return None
        pairs: list[tuple[Any, Any]] = []
        for a, b in zip(stmts, got, strict=True):
            xs, ys = (a, b) if isinstance(a, list) and isinstance(b, list) else ([a], [b])
            if len(xs) != len(ys) or any(type(x) is not type(y) or type(x) not in _FIELD_OF
                                         for x, y in zip(xs, ys, strict=True)):
                fast.READ_SYMBOLS.pop((at, new_chunk), None)
                return None
            pairs.extend(zip(xs, ys, strict=True))
        if not _shallow(y for _, y in pairs):
            fast.READ_SYMBOLS.pop((at, new_chunk), None)
            return None                     # (the ordinary way reports the depth)
        changes: dict[str, list[Any]] = {}
        for x, y in pairs:
            name = _FIELD_OF[type(x)]
            items = changes.get(name)
            if items is None:
                items = changes[name] = list(getattr(model, name))
            i = bisect_left(items, x.span.line, key=lambda v: v.span.line)
            while i < len(items) and items[i] is not x and items[i].span.line == x.span.line:
                i += 1
            if i >= len(items) or items[i] is not x:
                fast.READ_SYMBOLS.pop((at, new_chunk), None)
                return None
            items[i] = y
        fields: dict[str, Any] = {name: tuple(items) for name, items in changes.items()}
        new = replace(model, **fields)
        new.adopt(model)
        new.__dict__["_lines"] = lm
        self._split = cut
        _LAST_SPLIT[:] = [(text, cut.chunks)]
        del self._memo[key]
        self._memo[(at, new_chunk)] = got
        self._ends[(at, new_chunk)] = self._ends.pop(key)
        fast.READ_SYMBOLS.pop(key, None)
        fast.SAME_AS.pop(key, None)
        self._failed = self._found = None
        self._model = new
        return new


_FIELD_OF: dict[type, str] = {
    Trigger: "triggers", Precedes: "precedes", Named: "capabilities",
    Attribute: "attributes", Table: "tables", Pmf: "pmfs", Role: "roles",
    AgentType: "agent_types", Agent: "agents", Property: "properties"}
"""The model's field each kind of statement item goes to (``_assemble``'s buckets)."""


def _shallow(items: Iterable[Any]) -> bool:
    """Every expression of the items within ``MAX_EXPR_DEPTH`` (what
    ``_check_expression_depth`` asks of a model)."""
    exprs: list[E.Expr] = []
    for x in items:
        if isinstance(x, Pmf):
            exprs.append(x.body)
        elif isinstance(x, Role):
            if x.goodness is not None:
                exprs.append(x.goodness)
            exprs.extend(g.when for g in x.gains if g.when is not None)
        elif isinstance(x, Property) and x.body is not None:
            exprs.append(x.body)
    for e in exprs:
        stack = [(e, 1)]
        while stack:
            node, d = stack.pop()
            if d > MAX_EXPR_DEPTH:
                return False
            stack.extend((ch, d + 1) for ch in E.children(node))
    return True


def text_lines(m: Model) -> Model:
    """``m`` with every span on its text line (a copy of a model the language server's
    parser read at read lines, gmodsctl/model/lines.py; any other model is itself)."""
    from gmodsctl.parse.shift import real

    return real(m, line_map(m))  # type: ignore[no-any-return]


def _tail_failure(text: str, chunks: list[tuple[int, str]], k: int,
                  gave_up: tuple[int, list[int]] | None = None,
                  rows: Sequence[int] = ()) -> ParseFailure | None:
    """The syntax error a whole-text parse reports, found from piece ``k`` (the first
    that does not read: every piece before it parses) with lark over as few pieces as
    it takes: an error at the end of those is looked for again over twice as many. A
    syntax error while typing in a 10,000-goal model then costs what lies between the
    piece and the error, not 1-2 s of the whole text; None: the whole text decides."""
    return _first_failure(text, chunks, k, _blanked(chunks[k][1], gave_up, rows) if k > 0
                          else chunks[k][1])


def _blanked(chunk: str, gave_up: tuple[int, list[int]] | None, rows: Sequence[int]
             ) -> str:
    """The piece as lark needs it to find its first error, given where the line reader
    gave up (``fast.FAILED``, at the read lines ``rows``): every line before that parses,
    so of those only the goals still open there and the goal line just before are kept,
    the others blanked (every line and column stays where it is; a goal's body is the
    same state of the parser after any number of complete goals, and the goal before
    may still take a body). A half-typed goal line in a 10,000-goal tree is then parsed
    with its ancestors' lines, not the whole tree (tested against whole-text parses)."""
    if gave_up is None or not rows:
        return chunk
    at = _row_of(rows, gave_up[0])
    heads = {_row_of(rows, h) for h in gave_up[1]}
    if at is None or not at or None in heads:
        return chunk
    lines = chunk.split("\n")
    before = at - 1         # the line before, when a goal without a body: the parser
    while before >= 0 and (not lines[before].strip()    # has not closed it yet (a '{'
                           or lines[before].lstrip().startswith("//")):  # may follow),
        before -= 1         # so it is kept; blank lines and comments between are skipped
    if before >= 0 and not lines[before].lstrip().startswith("}"):
        heads.add(before)
    return "\n".join(ln if i >= at or i in heads else "" for i, ln in enumerate(lines))


def _first_failure(text: str, chunks: list[tuple[int, str]], k: int, piece: str,
                   once: bool = False) -> ParseFailure | None:
    """:func:`_tail_failure` with piece ``k``'s text given (``_blanked``); ``once``: only
    an error inside the piece (None when lark needs to read on)."""
    from gmodsctl.parse import lark_build

    offsets = [0, *accumulate(len(c) for _, c in chunks)]
    n = len(chunks)
    j = k + 1
    while True:
        segment = piece + text[offsets[k + 1]:offsets[j]] if j > k + 1 else piece
        got = lark_build.first_failure(segment, chunks[k][0], k == 0, text)
        if got is None:
            return None
        failure, at_end = got
        if not at_end or j >= n:
            return failure
        if once:
            return None
        j = min(n, k + 2 * (j - k))


def _row_of(rows: Sequence[int], n: int) -> int | None:
    """The index of read line ``n`` in ``rows`` (increasing), or None."""
    i = bisect_left(rows, n)
    return i if i < len(rows) and rows[i] == n else None


def _read_fast(chunk: str, rows: Sequence[int], first: bool,
               doomed: Callable[[Sequence[int]], bool] | None = None
               ) -> tuple[list[Any] | None, Sequence[int]]:
    """A piece's statements read by the fast readers at ``rows`` (its lines' read
    lines), and the read lines it was read at: ``rows``, or consecutive ones from its
    first when only the line reader could take them as they are and it does not read
    this piece (None: lark reads it, at those). ``doomed``: asked when the line reader
    gave up on the piece; True (its error is found) stops the other readers."""
    from gmodsctl.parse import fast

    if len(rows) > 1 and rows[-1] - rows[0] != len(rows) - 1:
        got = fast.read_lines(chunk, rows, first)
        if got is not None:
            return got, rows
        if doomed is not None and fast.FAILED[0] is not None and doomed(rows):
            return None, rows
        rows = range(rows[0], rows[0] + len(rows))   # room: the rows' own range
    return fast.read_with_symbols(chunk, rows[0], first), rows


def _check_expression_depth(m: Model, checked: dict[int, E.Expr] | None = None) -> None:
    """``checked``: the expressions found within the limit before, by id (the incremental
    parser keeps an unchanged declaration's objects: they need no second walk)."""
    exprs: list[E.Expr] = [p.body for p in m.pmfs]
    for r in m.roles:
        if r.goodness is not None:
            exprs.append(r.goodness)
        exprs.extend(g.when for g in r.gains if g.when is not None)
    exprs.extend(p.body for p in m.properties if p.body is not None)
    if checked is not None:
        old = dict(checked)
        checked.clear()
        checked.update((id(e), e) for e in exprs)
        exprs = [e for e in exprs if old.get(id(e)) is not e]
    for e in exprs:
        stack = [(e, 1)]
        while stack:
            node, d = stack.pop()
            if d > MAX_EXPR_DEPTH:
                raise TooDeep(f"an expression is nested more than {MAX_EXPR_DEPTH} deep",
                              node.span, "split the expression with `let`")
            stack.extend((ch, d + 1) for ch in E.children(node))


def bare_parser() -> Any:
    """The baseline for benchmarks: the same grammar, tree-building, with positions."""
    from gmodsctl.parse import lark_build

    return lark_build.bare_parser()


def bare_chunk_parser() -> Any:
    """Tree-building, with positions, for one declaration chunk (the symbol index)."""
    from gmodsctl.parse import lark_build

    return lark_build.bare_chunk_parser()


def parse_model_file(path: str | Path) -> Model:
    return parse_model(Path(path).read_text(encoding="utf-8"))


Kept = tuple[Leaves, Leaves, tuple[Inner, Inner]]
"""The previous version's leaves and this one's, the same for inner goals."""


def _assemble(statements: list[Any],
              old_flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] | None = None,
              new_flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] | None = None,
              leaves: Kept | None = None) -> Model:
    """Statements in source order -> the model; flattens the goal tree iteratively. A
    goal tree read before (the same node object, kept by the incremental parser with its
    unchanged text and line) reuses its flattened spec goals (``old_flat``, by node;
    ``new_flat`` gets this version's); in an edited tree, a leaf read before (the fast
    reader keeps the nodes of unchanged lines) under the same parent reuses its spec goal
    (``leaves``: the previous version's and this one's)."""
    name, name_span, model_meta = statements[0][1], statements[0][2], statements[0][3]
    title: str | None = None
    goals: list[SpecGoal] = []
    buckets: dict[str, list[Any]] = {k: [] for k in (
        "triggers", "precedes", "capabilities", "attributes", "characteristics", "tables",
        "pmfs", "roles", "agent_types", "agents", "properties")}
    kinds = {Trigger: "triggers", Precedes: "precedes", Named: "capabilities",
             Attribute: "attributes", Table: "tables", Pmf: "pmfs", Role: "roles",
             AgentType: "agent_types", Agent: "agents", Property: "properties"}
    for st in statements[1:]:
        items = st if isinstance(st, list) else [st]
        for item in items:
            if isinstance(item, tuple) and item[0] == "title":
                title = item[1]
            elif isinstance(item, _GoalNode):
                kept = old_flat.get(id(item)) if old_flat is not None else None
                flat = kept[1] if kept is not None and kept[0] is item else \
                    _flatten(item, leaves)
                if new_flat is not None:
                    new_flat[id(item)] = (item, flat)
                goals.extend(flat)
            elif isinstance(item, _Clause):
                buckets["characteristics"].extend(item.items)
            else:
                buckets[kinds[type(item)]].append(item)
    return Model(name=name, title=title, goals=tuple(goals), span=name_span, meta=model_meta,
                 **{k: tuple(v) for k, v in buckets.items()})


_spec_goal = maker(SpecGoal)
"""SpecGoal's constructor with the slots set directly (gmodsctl/_dataclass.py)."""


def _flatten(root: _GoalNode, leaves: Kept | None = None) -> list[SpecGoal]:
    out: list[SpecGoal] = []
    stack: list[tuple[_GoalNode, str | None, int]] = [(root, None, 1)]
    while stack:
        node, parent, depth = stack.pop()
        if depth > MAX_GOAL_DEPTH:
            raise TooDeep(f"goals are nested more than {MAX_GOAL_DEPTH} deep (at "
                          f"'{node.name}')", node.span, "flatten the goal tree")
        if leaves is not None and not node.body:
            kept = leaves[0].get(id(node))
            goal = kept[2] if kept is not None and kept[0] is node and kept[1] == parent \
                else _spec_goal(node.name, node.params, node.decomposition, parent, (),
                                node.span, node.meta)
            leaves[1][id(node)] = (node, parent, goal)
            out.append(goal)
            continue
        goal = _spec_goal(node.name, node.params, node.decomposition, parent,
                          tuple([ch.name for ch in node.body]), node.span, node.meta)
        if leaves is not None:       # an inner goal as it was: the previous object
            inner = leaves[2]
            was = inner[0].get((node.name, parent))
            if was is not None and was.children == goal.children and \
                    was.meta == goal.meta and was.decomposition == goal.decomposition and \
                    was.span == goal.span and same_params(was.params, goal.params):
                goal = was
            inner[1].setdefault((node.name, parent), goal)
        out.append(goal)
        stack.extend((ch, node.name, depth + 1) for ch in reversed(node.body))
    return out
