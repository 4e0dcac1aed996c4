"""The pieces of a parse that only moved to other lines (an edit above added or removed
lines): their last reading is copied with its spans moved (gmodsctl/parse/shift.py)
instead of read again, and a moved goal tree is kept as read, some lines off, until an
edit in it needs its nodes where they stand (the language server's IncrementalParser,
docs/editors.md)."""

from __future__ import annotations

from typing import Any

from gmodsctl.model.spec import Param, SpecGoal
from gmodsctl.parse.nodes import GoalNode
from gmodsctl.parse.shift import Shift

Leaves = dict[int, tuple[GoalNode, str | None, SpecGoal]]
"""A leaf goal node's spec goal, by node, with the parent it was made under."""
Inner = dict[tuple[str, str | None], SpecGoal]
"""An inner goal's spec goal, by name and parent (reused when every field is as it was,
so that an edit in a tree changes only the spec goals it edits: the checkers' delta)."""


class Moves:
    """The pieces of one parse whose text stood at another line in the last version:
    copied with their spans moved instead of read again (gmodsctl/parse/shift.py). A
    goal tree is not copied: its spec goals are, and the tree stays as it was read, some
    lines off (``stale``), until an edit in it needs its nodes
    (``IncrementalParser._materialize``)."""

    def __init__(self, memo: dict[tuple[int, str], list[Any]],
                 flat: dict[int, tuple[GoalNode, list[SpecGoal]]],
                 stale: dict[int, tuple[GoalNode, int]], leaves: Leaves,
                 inner: Inner, first: tuple[int, str] | None = None) -> None:
        """The last version's pieces read (``memo``), flattened trees (``flat``: a moved
        tree's spec goals go in), trees off their lines, leaves and inner goals, and its
        first piece (read as the model line: never another piece's reading)."""
        self._memo, self._flat, self._stale = memo, flat, stale
        self._first = first
        self._leaves, self._inner = leaves, inner
        self._by_text: dict[str, tuple[int, list[Any]]] | None = None
        self._shifts: dict[int, Shift] = {}
        self.stale: dict[int, tuple[GoalNode, int]] = {}

    def find(self, line: int, chunk: str) -> list[Any] | None:
        """The statements of ``chunk`` read at ``line``, from the last version's at
        another line (never the first piece: it is read as the model line)."""
        if self._by_text is None:
            first = self._first
            self._by_text = {c: (ln, st) for (ln, c), st in self._memo.items()
                             if ln > 1 and (ln, c) != first}
        hit = self._by_text.get(chunk)
        if hit is None or hit[0] == line:
            return None
        was, stmts = hit
        sh = self.shift(line - was)
        d = sh.lines
        new: list[Any] = []
        flat = self._flat
        for st in stmts:
            kept = flat.get(id(st)) if type(st) is GoalNode else None
            if kept is None or kept[0] is not st:
                new.append(sh(st))
                continue
            root = GoalNode(st.name, st.params, st.decomposition, st.body, st.span,
                             st.body_span, st.meta)     # the tree as read: a new handle
            before = self._stale.get(id(st))
            off = d + (before[1] if before is not None and before[0] is st else 0)
            goals = sh.goals(kept[1])
            flat[id(root)] = (root, goals)
            if off:
                self.stale[id(root)] = (root, off)
            else:       # back where it was read: its nodes stand right again, and its
                _pair(root, goals, self._leaves)   # leaves' spec goals are the copies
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
              moved: dict[int, Any]) -> tuple[dict[int, tuple[GoalNode, int]], Inner]:
        """The trees still off their lines (this version's and the older ones still
        in the text), and the inner spec goals to reuse next time, the moved ones'
        copies included."""
        stale = dict(self.stale)
        if self._stale:
            for stmts in memo.values():
                for st in stmts:
                    got = self._stale.get(id(st))
                    if got is not None and got[0] is st:
                        stale[id(st)] = got
        out_inner = dict(inner) if inner else dict(self._inner)
        for key, goal in self._inner.items():
            new_goal = moved.get(id(goal))
            if new_goal is not None:
                out_inner[key] = new_goal
        return stale, out_inner


def same_params(a: tuple[Param, ...], b: tuple[Param, ...], moved: int) -> bool:
    """The same parameters, written ``moved`` lines apart (a copy of a line's reading
    is equal to it but not the same object)."""
    if a is b and not moved:
        return True
    return a == b and all(
        (x.span[0] + moved, x.span[1], x.span[2] + moved, x.span[3]) == y.span
        for x, y in zip(a, b, strict=True))


def _pair(root: GoalNode, goals: list[SpecGoal], leaves: Leaves) -> None:
    """Each leaf of the tree with its spec goal (``goals``: the tree's, in the order
    ``_flatten`` gives: pre-order), into ``leaves``; nothing if they are not the tree's."""
    found: Leaves = {}
    it = iter(goals)
    stack: list[tuple[GoalNode, str | None]] = [(root, None)]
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


def materialized(root: GoalNode, off: int, goals: list[SpecGoal], leaves: Leaves
                  ) -> GoalNode | None:
    """A goal tree read ``off`` lines above where it now stands, moved there: its nodes
    copied with their spans moved and their spec goals' parameters (``goals``: the
    tree's spec goals, moved already, in the order ``_flatten`` gives: pre-order). Its
    leaves go into ``leaves``. None if the spec goals are not the tree's."""
    sh = Shift(off)
    span = sh.span
    it = iter(goals)
    stack: list[tuple[GoalNode, str | None, list[GoalNode] | None]] = [(root, None, None)]
    top: GoalNode | None = None
    while stack:
        node, parent, into = stack.pop()
        g = next(it, None)
        if g is None or g.name != node.name:
            return None
        new = GoalNode(node.name, g.params, node.decomposition, [], span(node.span),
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
