"""Parsing ``.gmods`` text into a :class:`Model`: cut into top-level declarations, each
read by the fast readers (:mod:`gmodsctl.parse.fast`) or by the grammar's callbacks
(:mod:`gmodsctl.parse.lark_build`: lark's LALR parser with an embedded transformer, so no
parse tree is ever built), then assembled. lark is imported only when a declaration
needs it."""

from __future__ import annotations

import gc
from bisect import bisect_left
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gmodsctl.model import expr as E
from gmodsctl.model.org import Agent, AgentType, Attribute, Named, Pmf, Role, Table
from gmodsctl.model.prop import Property
from gmodsctl.model.spec import Model, Param, Precedes, SpecGoal, Trigger
from gmodsctl.parse.cut import _LAST_SPLIT, Split, split_chunks
from gmodsctl.parse.errors import TooDeep
from gmodsctl.parse.literals import number, unquote
from gmodsctl.parse.nodes import Clause as _Clause
from gmodsctl.parse.nodes import GoalNode as _GoalNode
from gmodsctl.parse.shift import Shift

__all__ = ["IncrementalParser", "bare_chunk_parser", "bare_parser", "number",
           "parse_model", "parse_model_file", "split_chunks", "unquote"]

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
        self.moved = False
        patched = self._patch(text)
        if patched is not None:
            return patched
        memo: dict[tuple[int, str], list[Any]] = {}
        flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] = {}
        moves = _Moves(self)
        from gmodsctl.parse import fast

        was_enabled = gc.isenabled()
        gc.disable()      # the model's objects are acyclic: assembling them too
        try:
            below = self._below(text)
            if below is not None:     # lines moved: goal lines below the edit are moved
                fast.LINE_SHIFT[:] = [(below[0], moves.shift(below[1]))]
            chunks = self.cut(text)
            statements = _read_chunks(text, self._memo, memo, symbols=True, chunks=chunks,
                                      moved=moves.find if below is not None else None) \
                if chunks is not None else None
            leaves: Leaves = {}
            inner: Inner = {}
            model = _assemble(statements, self._flat, flat,
                              (self._leaves, leaves, (self._inner, inner),
                               moves.shift(below[1]) if below is not None else None)) \
                if statements is not None else None
        finally:
            fast.LINE_SHIFT.clear()
            if was_enabled:
                gc.enable()
        if statements is None or model is None:
            self._memo = {}
            self._flat = {}
            self._stale = {}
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
            root = _materialized(st, got[1], kept[1], leaves)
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

        sp, model = self._split, self._model
        if sp is None or model is None:
            return None
        edit = patch.line_edit(sp.text, text, sp.offsets)
        if edit is None:
            return None
        line_k, chunk = sp.chunks[edit.piece]
        stmts = self._memo.get((line_k, chunk))
        if stmts is None:
            return None
        if self._stale and any(id(st) in self._stale for st in stmts):
            stmts = self._materialize((line_k, chunk), stmts)
            if stmts is None:
                return None
        path = patch.path_to(stmts, edit.line)
        if path is None:
            return None
        old_leaf, old_root = path[-1], path[0]
        kept = self._leaves.get(id(old_leaf))
        flat = self._flat.get(id(old_root))
        if kept is None or kept[0] is not old_leaf or flat is None or flat[0] is not old_root:
            return None
        old_goal = kept[2]
        got = fast.read(edit.new, edit.line, False)
        if got is None:
            from gmodsctl.parse import lark_build

            got = lark_build.parse_chunk(edit.new, edit.line, False)
        if got is None or len(got) != 1 or not isinstance(got[0], _GoalNode):
            return None
        leaf = got[0]
        goal = patch.leaf_goal(old_goal, leaf)
        goals = model.goals
        i = bisect_left(goals, edit.line, key=lambda g: g.span.line)
        j = bisect_left(flat[1], edit.line, key=lambda g: g.span.line)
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
        del self._memo[(line_k, chunk)]
        self._memo[(line_k, new_chunk)] = [root if st is old_root else st for st in stmts]
        del self._flat[id(old_root)]
        self._flat[id(root)] = (root, [*flat[1][:j], goal, *flat[1][j + 1:]])
        del self._leaves[id(old_leaf)]
        self._leaves[id(leaf)] = (leaf, old_goal.parent, goal)
        new = replace(model, goals=(*goals[:i], goal, *goals[i + 1:]))
        new.adopt(model)
        self._model = new
        return new


class _Moves:
    """The pieces of one parse whose text stood at another line in the last version:
    copied with their spans moved instead of read again (gmodsctl/parse/shift.py). A
    goal tree is not copied: its spec goals are, and the tree stays as it was read, some
    lines off (``stale``), until an edit in it needs its nodes (``_materialize``)."""

    def __init__(self, parser: IncrementalParser) -> None:
        self._parser = parser
        self._by_text: dict[str, tuple[int, list[Any]]] | None = None
        self._shifts: dict[int, Shift] = {}
        self.stale: dict[int, tuple[_GoalNode, int]] = {}

    def find(self, line: int, chunk: str) -> list[Any] | None:
        """The statements of ``chunk`` read at ``line``, from the last version's at
        another line (never the first piece: it is read as the model line)."""
        p = self._parser
        if self._by_text is None:
            self._by_text = {c: (ln, st) for (ln, c), st in p._memo.items() if ln > 1}
        hit = self._by_text.get(chunk)
        if hit is None or hit[0] == line:
            return None
        was, stmts = hit
        sh = self.shift(line - was)
        d = sh.lines
        new: list[Any] = []
        flat = p._flat
        for st in stmts:
            kept = flat.get(id(st)) if type(st) is _GoalNode else None
            if kept is None or kept[0] is not st:
                new.append(sh(st))
                continue
            root = _GoalNode(st.name, st.params, st.decomposition, st.body, st.span,
                             st.body_span, st.meta)     # the tree as read: a new handle
            before = p._stale.get(id(st))
            off = d + (before[1] if before is not None and before[0] is st else 0)
            goals = sh.goals(kept[1])
            flat[id(root)] = (root, goals)
            if off:
                self.stale[id(root)] = (root, off)
            else:       # back where it was read: its nodes stand right again, and its
                _pair(root, goals, p._leaves)   # leaves' spec goals are the copies
            new.append(root)
        return new

    def shift(self, d: int) -> Shift:
        """The parse's copier for ``d`` lines (one per distance: shared sub-objects stay
        shared)."""
        sh = self._shifts.get(d)
        if sh is None:
            sh = self._shifts[d] = Shift(d)
        return sh

    def moved(self) -> dict[int, Any]:
        """Every copied object by its original's id (the originals are the last
        version's model: alive while the checks compare the versions)."""
        if len(self._shifts) == 1:
            return next(iter(self._shifts.values())).moved
        out: dict[int, Any] = {}
        for sh in self._shifts.values():
            out.update(sh.moved)
        return out

    def carry(self, memo: dict[tuple[int, str], list[Any]], inner: Inner,
              moved: dict[int, Any]) -> tuple[dict[int, tuple[_GoalNode, int]], Inner]:
        """The trees still off their lines (this version's and the older ones still
        in the text), and the inner spec goals to reuse next time, the moved ones'
        copies included."""
        p = self._parser
        stale = dict(self.stale)
        if p._stale:
            for stmts in memo.values():
                for st in stmts:
                    got = p._stale.get(id(st))
                    if got is not None and got[0] is st:
                        stale[id(st)] = got
        out_inner = dict(inner) if inner else dict(p._inner)
        for key, goal in p._inner.items():
            new_goal = moved.get(id(goal))
            if new_goal is not None:
                out_inner[key] = new_goal
        return stale, out_inner


def _same_params(a: tuple[Param, ...], b: tuple[Param, ...], moved: int) -> bool:
    """The same parameters, written ``moved`` lines apart (a copy of a line's reading
    is equal to it but not the same object)."""
    if a is b and not moved:
        return True
    return a == b and all(
        (x.span[0] + moved, x.span[1], x.span[2] + moved, x.span[3]) == y.span
        for x, y in zip(a, b, strict=True))


def _pair(root: _GoalNode, goals: list[SpecGoal], leaves: Leaves) -> None:
    """Each leaf of the tree with its spec goal (``goals``: the tree's, in the order
    ``_flatten`` gives: pre-order), into ``leaves``; nothing if they are not the tree's."""
    found: Leaves = {}
    it = iter(goals)
    stack: list[tuple[_GoalNode, str | None]] = [(root, None)]
    while stack:
        node, parent = stack.pop()
        g = next(it, None)
        if g is None or g.name != node.name or g.span != node.span:
            return
        if node.body:
            stack.extend((ch, node.name) for ch in reversed(node.body))
        else:
            found[id(node)] = (node, parent, g)
    if next(it, None) is None:
        leaves.update(found)


def _materialized(root: _GoalNode, off: int, goals: list[SpecGoal], leaves: Leaves
                  ) -> _GoalNode | None:
    """A goal tree read ``off`` lines above where it now stands, moved there: its nodes
    copied with their spans moved and their spec goals' parameters (``goals``: the
    tree's spec goals, moved already, in the order ``_flatten`` gives: pre-order). Its
    leaves go into ``leaves``. None if the spec goals are not the tree's."""
    sh = Shift(off)
    span = sh.span
    it = iter(goals)
    stack: list[tuple[_GoalNode, str | None, list[_GoalNode] | None]] = [(root, None, None)]
    top: _GoalNode | None = None
    while stack:
        node, parent, into = stack.pop()
        g = next(it, None)
        if g is None or g.name != node.name:
            return None
        new = _GoalNode(node.name, g.params, node.decomposition, [], span(node.span),
                        span(node.body_span), node.meta)
        if into is None:
            top = new
        else:
            into.append(new)
        if node.body:
            stack.extend((ch, node.name, new.body) for ch in reversed(node.body))
        else:
            leaves[id(new)] = (new, parent, g)
    return top if next(it, None) is None else None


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


Leaves = dict[int, tuple[_GoalNode, str | None, SpecGoal]]
"""A leaf goal node's spec goal, by node, with the parent it was made under."""
Inner = dict[tuple[str, str | None], SpecGoal]
"""An inner goal's spec goal, by name and parent (reused when every field is as it was,
so that an edit in a tree changes only the spec goals it edits: the checkers' delta)."""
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
                if was.span == goal.span and _same_params(was.params, goal.params, 0):
                    goal = was
                elif sh is not None and sh.span(was.span) == goal.span and \
                        _same_params(was.params, goal.params, sh.lines):
                    goal = sh.goals([was])[0]   # as it was, moved with the lines
            inner[1].setdefault((node.name, parent), goal)
        out.append(goal)
        stack.extend((ch, node.name, depth + 1) for ch in reversed(node.body))
    return out
