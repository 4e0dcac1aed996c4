"""Parsing ``.gmods`` text into a :class:`Model`: cut into top-level declarations, each
read by the fast readers (:mod:`gmodsctl.parse.fast`) or by the grammar's callbacks
(:mod:`gmodsctl.parse.lark_build`: lark's LALR parser with an embedded transformer, so no
parse tree is ever built), then assembled. lark is imported only when a declaration
needs it."""

from __future__ import annotations

import gc
import re
from bisect import bisect_right
from pathlib import Path
from typing import Any

from gmodsctl.model import expr as E
from gmodsctl.model.org import Agent, AgentType, Attribute, Named, Pmf, Role, Table
from gmodsctl.model.prop import Property
from gmodsctl.model.spec import Model, Precedes, SpecGoal, Trigger
from gmodsctl.parse.errors import TooDeep
from gmodsctl.parse.lexical import segments
from gmodsctl.parse.literals import number, unquote
from gmodsctl.parse.nodes import Clause as _Clause
from gmodsctl.parse.nodes import GoalNode as _GoalNode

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
                 chunks: list[tuple[int, str]] | None = None) -> list[Any] | None:
    """The statements of every top-level declaration (reused from ``old`` when the same
    text stands at the same line; every piece read is put in ``memo``), or None when
    there is nothing to cut or some piece does not parse. ``symbols``: also keep the
    symbols of what the line reader reads, for the index (the language server)."""
    from gmodsctl.parse import fast

    if chunks is None:
        chunks = split_chunks(text)
    if chunks is None:
        return None
    if symbols:
        fast.READ_SYMBOLS.clear()
        fast.next_version()
    read = fast.read_with_symbols if symbols else fast.read
    statements: list[Any] = []
    for i, (line, chunk) in enumerate(chunks):
        got: Any = old.get((line, chunk))
        if got is None:
            got = read(chunk, line, i == 0)
        if got is None:
            from gmodsctl.parse import lark_build

            got = lark_build.parse_chunk(chunk, line, i == 0)
            if got is None:
                return None
        memo[(line, chunk)] = got
        statements.extend(got)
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



_CHUNK_START = re.compile(r"(@|(goal|trigger|capability|attribute|characteristic|table|pmf|"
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
        memo: dict[tuple[int, str], list[Any]] = {}
        flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] = {}
        was_enabled = gc.isenabled()
        gc.disable()      # the model's objects are acyclic: assembling them too
        try:
            chunks = self.cut(text)
            statements = _read_chunks(text, self._memo, memo, symbols=True,
                                      chunks=chunks) if chunks is not None else None
            leaves: Leaves = {}
            inner: Inner = {}
            model = _assemble(statements, self._flat, flat,
                              (self._leaves, leaves, (self._inner, inner))) \
                if statements is not None else None
        finally:
            if was_enabled:
                gc.enable()
        if statements is None or model is None:
            self._memo = {}
            self._flat = {}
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
        return model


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
Kept = tuple[Leaves, Leaves, tuple[Inner, Inner]]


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
            if was is not None and was.params is goal.params and was.span == goal.span and \
                    was.children == goal.children and was.meta == goal.meta and \
                    was.decomposition == goal.decomposition:
                goal = was
            inner[1].setdefault((node.name, parent), goal)
        out.append(goal)
        stack.extend((ch, node.name, depth + 1) for ch in reversed(node.body))
    return out
