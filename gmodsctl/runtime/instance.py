"""Instance goals (Def. 3.3) and their states."""

from __future__ import annotations

from dataclasses import field
from enum import StrEnum

from gmodsctl._dataclass import dataclass


class State(StrEnum):
    TRIGGERED = "triggered"  # exists; waiting on `precedes` or on a waiting parent
    ACTIVE = "active"        # may be pursued, raise events, be assigned
    ACHIEVED = "achieved"    # final
    FAILED = "failed"        # final
    OBVIATED = "obviated"    # final: an ancestor finished first
    REMOVED = "removed"      # final: a negative trigger or the supervisor removed it


_new_instance = object.__new__

FINAL = frozenset({State.ACHIEVED, State.FAILED, State.OBVIATED, State.REMOVED})


@dataclass(eq=False, slots=True)
class Instance:
    """An instance goal. ``trig`` is the parameter group of the trigger that created it
    (Function 5.8; the start values for the root, the explicit values of a supervisor
    ``create``); ``mod`` the latest modification per key (Function 5.10); ``init`` the
    initial values (Function 5.11)."""

    id: str
    spec: str
    parent: Instance | None
    state: State
    values: dict[str, str]
    init: dict[str, str]
    trig: dict[str, str]
    trigger: str
    mod: dict[str, str] = field(default_factory=dict)
    children: list[Instance] = field(default_factory=list)
    seq: int = 0
    """Creation order (reports sort by it without indexing every instance)."""
    live_kids: int = 0
    failed_kids: int = 0
    achieved_kids: int = 0
    """Children counts the engine keeps, so an AND/OR verdict costs O(1), not a scan of
    every child on every completion (Function 3.3's children, by state)."""

    @property
    def live(self) -> bool:
        return self.state not in FINAL

    def twin(self, parent: Instance | None) -> Instance:
        """A copy for a forked engine (children are set by the caller): its own values and
        mod; init and trig are shared, never changed in place (a reading that sets init
        replaces the dict). Built attribute by attribute: the bounded model checker makes
        millions of these."""
        c = _new_instance(Instance)
        c.id, c.spec, c.parent, c.state, c.trigger = self.id, self.spec, parent, self.state, \
            self.trigger
        c.values, c.init, c.trig, c.mod = dict(self.values), self.init, self.trig, \
            dict(self.mod)
        c.children, c.seq = [], self.seq
        c.live_kids, c.failed_kids, c.achieved_kids = self.live_kids, self.failed_kids, \
            self.achieved_kids
        return c

    def ancestors_or_self(self) -> list[Instance]:
        out: list[Instance] = []
        node: Instance | None = self
        while node is not None:
            out.append(node)
            node = node.parent
        return out

    def subtree(self) -> list[Instance]:
        out: list[Instance] = []
        stack = [self]
        while stack:
            node = stack.pop()
            out.append(node)
            stack.extend(reversed(node.children))
        return out

    def is_under(self, other: Instance) -> bool:
        node: Instance | None = self
        while node is not None:
            if node is other:
                return True
            node = node.parent
        return False
