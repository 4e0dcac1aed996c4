"""The commonest edit in a goal tree, patched instead of re-read: the text of one leaf
goal line changed (its parameters, their types, a comment), the goal kept its name, and
nothing else changed. The incremental parser and the symbol index each patch their own
record of the piece (docs/editors.md, "What is recomputed when"); anything else goes the
ordinary way. Both patches give what a whole parse gives (property-tested against
``parse_model`` and ``build_index``)."""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import replace
from typing import Any

from gmodsctl._dataclass import dataclass
from gmodsctl.model.spec import SpecGoal
from gmodsctl.parse.nodes import GoalNode

MAX_LINE = 4000
"""Longer changed lines go the ordinary way."""


@dataclass(frozen=True)
class LineEdit:
    """One changed line: its number, its offset (the same in both texts), old and new
    text, and the piece of the old cut it lies in."""

    line: int
    start: int
    old: str
    new: str
    piece: int


def line_edit(old: str, text: str, offsets: list[int]) -> LineEdit | None:
    """The one line whose text differs, when the texts differ within one line that, old
    and new, is a leaf goal line of the one-declaration-per-line layout (so that the cut,
    the tree's shape and every other line are unchanged)."""
    from gmodsctl.parse.cut import _CHUNK_START, _common_prefix, _common_suffix
    from gmodsctl.parse.fast import _GOAL_LINE, _ODD_SPACE

    if old == text:
        return None
    p = _common_prefix(old, text)
    s = _common_suffix(old, text, min(len(old), len(text)) - p)
    end_old, end_new = len(old) - s, len(text) - s
    if end_old - p > MAX_LINE or end_new - p > MAX_LINE or \
            "\n" in old[p:end_old] or "\n" in text[p:end_new]:
        return None
    start = old.rfind("\n", 0, p) + 1
    stop_old, stop_new = old.find("\n", end_old), text.find("\n", end_new)
    if stop_old < 0 or stop_new < 0 or stop_old - start > MAX_LINE or \
            stop_new - start > MAX_LINE:
        return None
    rows = (old[start:stop_old], text[start:stop_new])
    names = []
    for row in rows:
        if _CHUNK_START.match(row) or "/*" in row or "*/" in row or \
                _ODD_SPACE.search(row) is not None:
            return None
        m = _GOAL_LINE.fullmatch(row)
        if m is None or m.group(6) is not None:
            return None
        names.append(m.group(2))
    if names[0] != names[1]:
        return None
    return LineEdit(old.count("\n", 0, start) + 1, start, rows[0], rows[1],
                    bisect_right(offsets, start) - 1)


def path_to(roots: list[Any], line: int) -> list[GoalNode] | None:
    """The goal nodes from a root down to the leaf at ``line`` (the tree in source
    order: each node's body lies within its braces)."""
    level: list[Any] = roots
    path: list[GoalNode] = []
    while True:
        found = None
        for node in level:
            if not isinstance(node, GoalNode):
                continue
            if not node.body and node.span.line == line:
                found = node
                break
            if node.body and node.span.line < line <= node.body_span.end_line:
                found = node
                break
        if found is None:
            return None
        path.append(found)
        if not found.body:
            return path
        level = found.body


def rebuilt(path: list[GoalNode], leaf: GoalNode) -> GoalNode:
    """The root of the tree with the path's leaf replaced: new nodes along the path,
    every other node shared (nodes are never changed once built)."""
    new: GoalNode = leaf
    for old_child, parent in zip(reversed(path), reversed(path[:-1]), strict=False):
        body = [new if ch is old_child else ch for ch in parent.body]
        new = replace(parent, body=body)
    return new


def leaf_goal(old: SpecGoal, node: GoalNode) -> SpecGoal:
    return SpecGoal(node.name, node.params, node.decomposition,  # type: ignore[arg-type]
                    old.parent, (), node.span, node.meta)
