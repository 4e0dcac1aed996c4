"""What every runtime operation returns or raises, shared by the engine, the organization
operations and everything above them (a module of its own so no import goes back up)."""

from __future__ import annotations

from dataclasses import field

from gmodsctl._dataclass import dataclass
from gmodsctl.runtime.instance import State


class Refused(Exception):
    """An operation that cannot be carried out; the state is unchanged."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass
class StepResult:
    """What one operation did: the material of the run log (appendix E's spirit)."""

    created: list[str] = field(default_factory=list)
    states: dict[str, State] = field(default_factory=dict)
    changed: dict[str, dict[str, str]] = field(default_factory=dict)  # instance -> key -> value
    explicit: set[tuple[str, str]] = field(default_factory=set)
    """Changed (instance, key) pairs that are *not* inherited: set on the instance itself
    or supplied by its trigger. Every other changed value came from the parent (``*``)."""

    def inherited(self, inst: str, key: str) -> bool:
        return inst in self.changed and key in self.changed[inst] and \
            (inst, key) not in self.explicit
    affected: list[str] = field(default_factory=list)
    notified: list[tuple[str, str]] = field(default_factory=list)  # (agent, instance)
    messages: list[str] = field(default_factory=list)

    def touched(self) -> set[str]:
        return set(self.created) | set(self.states) | set(self.changed)

    def value_touched(self) -> list[str]:
        """The instances whose Constraint 5.2-5.5 slots (values, init, trigger values,
        mod) the operation set: created or changed. A state change alone reads none of
        them, so the runtime checker looks only here (and at their children)."""
        return [*self.created, *self.changed]
