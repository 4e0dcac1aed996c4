"""Parsing ``.gmods`` text into a :class:`Model`: cut into top-level declarations, each
read by the fast readers (:mod:`gmodsctl.parse.fast`) or by the grammar's callbacks
(:mod:`gmodsctl.parse.lark_build`: lark's LALR parser with an embedded transformer, so no
parse tree is ever built), then assembled. lark is imported only when a declaration
needs it."""

from __future__ import annotations

import gc
from bisect import bisect_left, bisect_right
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gmodsctl.model import expr as E
from gmodsctl.model.lines import GAP, VIRTUAL, LineMap, line_map
from gmodsctl.model.org import Agent, AgentType, Attribute, Named, Pmf, Role, Table
from gmodsctl.model.prop import Property
from gmodsctl.model.spec import Model, Precedes, SpecGoal, Trigger
from gmodsctl.parse.cut import _LAST_SPLIT, Split, split_chunks
from gmodsctl.parse.errors import ParseFailure, TooDeep
from gmodsctl.parse.literals import number, unquote
from gmodsctl.parse.moves import Inner, Leaves, Moves, materialized, same_params
from gmodsctl.parse.nodes import Clause as _Clause
from gmodsctl.parse.nodes import GoalNode as _GoalNode
from gmodsctl.parse.shift import Shift

__all__ = ["IncrementalParser", "bare_chunk_parser", "bare_parser", "layout", "number",
           "parse_model", "parse_model_file", "split_chunks", "text_lines", "unquote"]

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
        self.moved = False
        """The last parse copied declarations that moved to other lines."""
        self._stale: dict[int, tuple[_GoalNode, int]] = {}
        """Goal trees moved to other lines whose nodes still hold the lines they were
        read at, by root: how many lines off they are (their spec goals are moved)."""
        self._model: Model | None = None
        self._starts: list[int] | None = None
        """The read line of each piece of the last version (``_split``'s)."""
        self._lines: LineMap | None = None
        """The last version's read lines (gmodsctl/model/lines.py)."""
        self._first: tuple[int, str] | None = None
        """The last version's first piece, by read line and text (never moved: it is
        read as the model line)."""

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
        self.moved = False
        patched = self._patch(text)
        if patched is not None:
            return patched
        try:
            return self._parse(text)
        except ParseFailure as err:   # a limit: at a read line; the text's, as the CLI
            lm = self._lines
            if lm is None:
                raise
            raise type(err)(lm.text(err.message), lm.span(err.span),
                            lm.text(err.hint) if err.hint else err.hint) from None

    def _parse(self, text: str) -> Model:
        memo: dict[tuple[int, str], list[Any]] = {}
        flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] = {}
        moves = Moves(self._memo, self._flat, self._stale, self._leaves, self._inner,
                      self._first)
        from gmodsctl.parse import fast

        was_enabled = gc.isenabled()
        gc.disable()      # the model's objects are acyclic: assembling them too
        old_split, old_starts = self._split, self._starts
        statements: list[Any] | None = None
        model: Model | None = None
        leaves: Leaves = {}
        inner: Inner = {}
        try:
            below = self._below(text)
            chunks = self.cut(text)
            if chunks is not None:
                starts, fresh = layout(old_split, old_starts, chunks)
                self._starts = starts
                self._lines = lines = LineMap(starts, [ln for ln, _ in chunks],
                                              [c.count("\n") + 1 for _, c in chunks])
                fast.READ_LINES[:] = [lines]
                shift = None
                if below is not None and not fresh:   # lines moved inside the edited
                    k = bisect_right(lines.lines, below[0]) - 1   # piece: its goal lines
                    shift = moves.shift(below[1])      # below the edit are moved
                    fast.LINE_SHIFT[:] = [(starts[k] + below[0] - chunks[k][0], shift)]
                read_at = [(v, c) for v, (_, c) in zip(starts, chunks, strict=True)]
                statements = _read_chunks(text, self._memo, memo, symbols=True,
                                          chunks=read_at,
                                          moved=moves.find if fresh and self._memo else None)
                self._first = read_at[0]
                model = _assemble(statements, self._flat, flat,
                                  (self._leaves, leaves, (self._inner, inner), shift)) \
                    if statements is not None else None
        finally:
            fast.LINE_SHIFT.clear()
            if was_enabled:
                gc.enable()
        if statements is None or model is None:
            self._memo = {}
            self._flat = {}
            self._stale = {}
            self._starts = self._lines = None
            fast.READ_LINES[:] = [None]
            return _parse_whole(text)
        self._memo = memo
        self._flat = flat
        moved = moves.moved()
        self.moved = bool(moved)
        if leaves:                  # a version that flattened no tree keeps the older ones
            self._leaves = leaves
        if moved:
            self._stale, self._inner = moves.carry(memo, inner if leaves else {}, moved)
            self._depth_checked = {id(e): e for e in (
                moved.get(i, e) for i, e in self._depth_checked.items())}
        elif leaves:
            self._inner = inner
        try:
            _check_expression_depth(model, self._depth_checked)
        except TooDeep:
            self._depth_checked.clear()
            raise
        if self._model is not None:
            model.adopt(self._model)
            if moved:
                model.__dict__["_moved"] = (self._model, moved)
        model.__dict__["_lines"] = self._lines
        self._model = model
        return model


    def _materialize(self, key: tuple[int, str], stmts: list[Any]) -> list[Any] | None:
        """The piece's statements with its moved trees' nodes where the trees now stand
        (an edit in the tree is about to be patched by line)."""
        out: list[Any] = []
        for st in stmts:
            got = self._stale.get(id(st))
            if got is None or got[0] is not st:
                out.append(st)
                continue
            kept = self._flat.get(id(st))
            if kept is None or kept[0] is not st:
                return None
            leaves: Leaves = {}
            root = materialized(st, got[1], kept[1], leaves)
            if root is None:
                return None
            del self._stale[id(st)]
            del self._flat[id(st)]
            self._flat[id(root)] = (root, kept[1])
            self._leaves.update(leaves)
            out.append(root)
        self._memo[key] = out
        return out

    def _below(self, text: str) -> tuple[int, int] | None:
        """(first line, lines moved): from that line of ``text`` on, every line is the
        last version's line that many lines higher (an edit above added or removed
        lines); None when no line moved."""
        from gmodsctl.parse.cut import _common_prefix, _common_suffix

        sp = self._split
        if sp is None:
            return None
        old = sp.text
        moved = text.count("\n") - old.count("\n")
        if not moved:
            return None
        p = _common_prefix(old, text)
        start = len(text) - _common_suffix(old, text, min(len(old), len(text)) - p)
        if start > 0 and text[start - 1] != "\n":     # the first line wholly after it
            nl = text.find("\n", start)
            if nl < 0:
                return None
            start = nl + 1
        return text.count("\n", 0, start) + 1, moved

    def _patch(self, text: str) -> Model | None:
        """The last version with one leaf goal line's text changed (gmodsctl/parse/
        patch.py): the line read alone, the path from its root to it rebuilt, the spec
        goal replaced in place. None when the edit is anything else."""
        from dataclasses import replace

        from gmodsctl.parse import fast, patch

        sp, model, starts = self._split, self._model, self._starts
        if sp is None or model is None or starts is None or len(starts) != len(sp.chunks):
            return None
        edit = patch.line_edit(sp.text, text, sp.offsets)
        if edit is None:
            return None
        line_k, chunk = sp.chunks[edit.piece]
        at_k = starts[edit.piece]           # the piece's read line
        line = at_k + edit.line - line_k    # the edited line's
        stmts = self._memo.get((at_k, chunk))
        if stmts is None:
            return None
        if self._stale and any(id(st) in self._stale for st in stmts):
            stmts = self._materialize((at_k, chunk), stmts)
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
        del self._flat[id(old_root)]
        self._flat[id(root)] = (root, [*flat[1][:j], goal, *flat[1][j + 1:]])
        del self._leaves[id(old_leaf)]
        self._leaves[id(leaf)] = (leaf, old_goal.parent, goal)
        new = replace(model, goals=(*goals[:i], goal, *goals[i + 1:]))
        new.adopt(model)
        new.__dict__["_lines"] = self._lines
        self._model = new
        return new


def text_lines(m: Model) -> Model:
    """``m`` with every span on its text line (a copy of a model the language server's
    parser read at read lines, gmodsctl/model/lines.py; any other model is itself)."""
    from gmodsctl.parse.shift import real

    return real(m, line_map(m))  # type: ignore[no-any-return]


def layout(old: Split | None, old_starts: list[int] | None,
           chunks: list[tuple[int, str]]) -> tuple[list[int], bool]:
    """Each piece's read line (gmodsctl/model/lines.py), and whether the layout is fresh.
    The pieces before and after an edit keep the read lines they had (the same text in
    the same order: their objects are kept as they are, wherever the text now puts
    them); each piece in between takes the read line of the piece it replaces when that
    still fits, else a place in the room between its neighbours. With no room left (32
    pieces inserted at one place), every piece is laid out afresh: the last version's
    pieces are then copied with their spans moved (gmodsctl/parse/moves.py)."""
    fresh = [ln * GAP for ln, _ in chunks]
    if old is None or old_starts is None or len(old_starts) != len(old.chunks):
        return fresh, True
    oc = old.chunks
    n, m = len(chunks), len(oc)
    top = min(n, m)
    p = 0
    while p < top and oc[p][1] == chunks[p][1]:
        p += 1
    s = 0
    while s < top - p and oc[m - 1 - s][1] == chunks[n - 1 - s][1]:
        s += 1
    starts = old_starts[:p] + [0] * (n - p - s) + old_starts[m - s:]
    prev_end = old_starts[p - 1] + oc[p - 1][1].count("\n") + 1 if p else VIRTUAL
    limit = old_starts[m - s] if s else None
    sizes = [chunks[k][1].count("\n") + 1 for k in range(p, n - s)]
    need = sum(sizes)
    for i, size in enumerate(sizes):
        need -= size                  # what the pieces after this one take
        cand: int | None = old_starts[p + i] if p + i < m - s else None
        if cand is None or cand < prev_end or \
                (limit is not None and cand + size + need > limit):
            if limit is None:
                cand = prev_end + GAP
            else:
                room = limit - prev_end - size - need
                if room < 0:
                    return fresh, True
                cand = prev_end + room // (len(sizes) - i + 1)
        starts[p + i] = cand
        prev_end = cand + size
    return starts, False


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


Kept = tuple[Leaves, Leaves, tuple[Inner, Inner], Shift | None]
"""The previous version's leaves and this one's, the same for inner goals, and the
Shift of the goal lines read below an edit that moved lines (fast.MOVED_LEAVES)."""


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


def _flatten(root: _GoalNode, leaves: Kept | None = None) -> list[SpecGoal]:
    from gmodsctl.parse.fast import MOVED_LEAVES as moved_leaves

    out: list[SpecGoal] = []
    stack: list[tuple[_GoalNode, str | None, int]] = [(root, None, 1)]
    while stack:
        node, parent, depth = stack.pop()
        if depth > MAX_GOAL_DEPTH:
            raise TooDeep(f"goals are nested more than {MAX_GOAL_DEPTH} deep (at "
                          f"'{node.name}')", node.span, "flatten the goal tree")
        if leaves is not None and not node.body:
            kept = leaves[0].get(id(node))
            if (kept is None or kept[0] is not node) and leaves[3] is not None:
                was = moved_leaves.get(id(node))  # a line read before lines moved: its
                old = leaves[0].get(id(was))       # spec goal moved the same way
                if old is not None and old[0] is was:
                    kept = (node, old[1], leaves[3].goals([old[2]])[0])
            goal = kept[2] if kept is not None and kept[0] is node and kept[1] == parent \
                else SpecGoal(node.name, node.params,
                              node.decomposition,  # type: ignore[arg-type]
                              parent, (), node.span, node.meta)
            leaves[1][id(node)] = (node, parent, goal)
            out.append(goal)
            continue
        goal = SpecGoal(node.name, node.params, node.decomposition,  # type: ignore[arg-type]
                        parent, tuple(ch.name for ch in node.body), node.span, node.meta)
        if leaves is not None:       # an inner goal as it was: the previous object
            inner = leaves[2]
            was = inner[0].get((node.name, parent))
            sh = leaves[3]
            if was is not None and was.children == goal.children and \
                    was.meta == goal.meta and was.decomposition == goal.decomposition:
                if was.span == goal.span and same_params(was.params, goal.params, 0):
                    goal = was
                elif sh is not None and sh.span(was.span) == goal.span and \
                        same_params(was.params, goal.params, sh.lines):
                    goal = sh.goals([was])[0]   # as it was, moved with the lines
            inner[1].setdefault((node.name, parent), goal)
        out.append(goal)
        stack.extend((ch, node.name, depth + 1) for ch in reversed(node.body))
    return out
