"""Typed trace operations. Each carries its line and source text for reports."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Op:
    line: int = field(default=0, kw_only=True, compare=False)
    text: str = field(default="", kw_only=True, compare=False)


@dataclass(frozen=True)
class ModelRef(Op):
    path: str


@dataclass(frozen=True)
class SemanticsOp(Op):
    name: str


@dataclass(frozen=True)
class Start(Op):
    values: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class Assign(Op):
    agent: str
    goal: str
    role: str | None = None


@dataclass(frozen=True)
class Unassign(Op):
    agent: str
    goal: str


@dataclass(frozen=True)
class Event(Op):
    name: str
    values: tuple[tuple[str, str], ...]
    by: str


@dataclass(frozen=True)
class Achieve(Op):
    goal: str


@dataclass(frozen=True)
class Fail(Op):
    goal: str


@dataclass(frozen=True)
class Modify(Op):
    goal: str
    values: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class Create(Op):
    spec: str
    values: tuple[tuple[str, str], ...]
    under: str


@dataclass(frozen=True)
class Remove(Op):
    goal: str


@dataclass(frozen=True)
class AddAgent(Op):
    name: str
    type: str | None
    possesses: tuple[tuple[str, float], ...] = ()
    has: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class RemoveAgent(Op):
    name: str


@dataclass(frozen=True)
class SetValue(Op):
    agent: str
    kind: str  # possesses | has
    key: str
    value: float


@dataclass(frozen=True)
class Allocate(Op):
    algorithm: str = "greedy"
    seed: int | None = None


@dataclass(frozen=True)
class Reorganize(Op):
    algorithm: str | None  # None: off


@dataclass(frozen=True)
class Expect(Op):
    """kind: value | state | notified | not-notified | count | assigned | unassigned |
    constraints."""

    kind: str
    subject: str = ""
    key: str = ""
    cmp: str = "=="
    value: str = ""


@dataclass(frozen=True)
class ExpectRefused(Op):
    """The operation must be refused (and so change nothing)."""

    op: Op


Operation = (Start | Assign | Unassign | Event | Achieve | Fail | Modify | Create | Remove
             | AddAgent | RemoveAgent | SetValue | Allocate | Reorganize)
"""The operations that change a run (not expectations, not header lines). A new one goes
here, and mypy then shows every ``match`` that does not handle it (``assert_never``)."""
OPERATIONS = (Start, Assign, Unassign, Event, Achieve, Fail, Modify, Create, Remove, AddAgent,
              RemoveAgent, SetValue, Allocate, Reorganize)


@dataclass(frozen=True)
class Trace:
    path: str
    ops: tuple[Op, ...]

    @property
    def model_path(self) -> str | None:
        for op in self.ops:
            if isinstance(op, ModelRef):
                return op.path
        return None

    @property
    def semantics(self) -> str | None:
        for op in self.ops:
            if isinstance(op, SemanticsOp):
                return op.name
        return None
