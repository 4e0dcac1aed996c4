"""Parsing ``.gmods`` text into a :class:`Model`: cut into top-level declarations, each
read by the fast readers (:mod:`gmodsctl.parse.fast`) or by the grammar's callbacks
(:mod:`gmodsctl.parse.lark_build`: lark's LALR parser with an embedded transformer, so no
parse tree is ever built), then assembled. lark is imported only when a declaration
needs it."""

from __future__ import annotations

import gc
import re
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
                 memo: dict[tuple[int, str], list[Any]], symbols: bool = False
                 ) -> list[Any] | None:
    """The statements of every top-level declaration (reused from ``old`` when the same
    text stands at the same line; every piece read is put in ``memo``), or None when
    there is nothing to cut or some piece does not parse. ``symbols``: also keep the
    symbols of what the line reader reads, for the index (the language server)."""
    from gmodsctl.parse import fast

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
    cuts = [0]
    in_block = False
    only_annotations = False
    for i, line in enumerate(lines):
        starts = not in_block and i > 0 and _CHUNK_START.match(line) is not None
        if starts and not only_annotations:
            cuts.append(i)
        if not in_block and line.strip():
            code = line.lstrip()
            if not code.startswith("//"):
                only_annotations = code.startswith("@") and (starts or only_annotations)
        if "/*" in line or in_block:
            in_block = segments(line, in_block)[1]
    if len(cuts) < 2:
        return None
    cuts.append(len(lines))
    return [(cuts[k] + 1, "\n".join(lines[cuts[k]:cuts[k + 1]]) +
             ("\n" if k + 2 < len(cuts) else "")) for k in range(len(cuts) - 1)]


class IncrementalParser:
    """``parse_model`` that remembers the parsed top-level declarations of the previous
    text: an editor re-parses only what an edit touched (``gmodsctl lsp``). The result
    equals ``parse_model``'s, spans included (property-tested); when any piece does not
    parse, the whole text is parsed again so that the error is exactly the CLI's."""

    def __init__(self) -> None:
        self._memo: dict[tuple[int, str], list[Any]] = {}
        self._flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] = {}
        self._leaves: Leaves = {}

    def parse(self, text: str) -> Model:
        memo: dict[tuple[int, str], list[Any]] = {}
        flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] = {}
        was_enabled = gc.isenabled()
        gc.disable()      # the model's objects are acyclic: assembling them too
        try:
            statements = _read_chunks(text, self._memo, memo, symbols=True)
            leaves: Leaves = {}
            model = _assemble(statements, self._flat, flat, (self._leaves, leaves)) \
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
        _check_expression_depth(model)
        return model


def _check_expression_depth(m: Model) -> None:
    exprs: list[E.Expr] = [p.body for p in m.pmfs]
    for r in m.roles:
        if r.goodness is not None:
            exprs.append(r.goodness)
        exprs.extend(g.when for g in r.gains if g.when is not None)
    exprs.extend(p.body for p in m.properties if p.body is not None)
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


def _assemble(statements: list[Any],
              old_flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] | None = None,
              new_flat: dict[int, tuple[_GoalNode, list[SpecGoal]]] | None = None,
              leaves: tuple[Leaves, Leaves] | None = None) -> Model:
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


def _flatten(root: _GoalNode, leaves: tuple[Leaves, Leaves] | None = None
             ) -> list[SpecGoal]:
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
        out.append(SpecGoal(node.name, node.params, node.decomposition,  # type: ignore[arg-type]
                            parent, tuple(ch.name for ch in node.body), node.span, node.meta))
        stack.extend((ch, node.name, depth + 1) for ch in reversed(node.body))
    return out
