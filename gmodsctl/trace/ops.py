"""Typed trace operations. Each carries its line and source text for reports; an operation
that changes a run is a :class:`Step` that knows how it is parsed, printed and applied."""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from dataclasses import field
from typing import TYPE_CHECKING, Any, ClassVar

from gmodsctl._dataclass import dataclass
from gmodsctl.runtime.results import Refused, StepResult

if TYPE_CHECKING:
    from gmodsctl.runtime.engine import Engine


@dataclass(frozen=True, slots=True)
class Op:
    """A trace line, with where it stands (``line``, ``text``) for messages."""

    line: int = field(default=0, kw_only=True, compare=False)
    text: str = field(default="", kw_only=True, compare=False)


@dataclass(frozen=True, slots=True)
class ModelRef(Op):
    """``model "path"``: the model the trace runs on."""

    path: str


@dataclass(frozen=True, slots=True)
class SemanticsOp(Op):
    """``semantics NAME``: the reading the rest of the trace runs under."""

    name: str


class Step(Op, ABC):
    """An operation that changes a run. Everything about one lives on its class (issue 11;
    ARCHITECTURE.md, recipes): the grammar rules that build it (``RULES``, the rule names
    in grammar/trace.lark) and :meth:`build`, its canonical text (:meth:`render`, which
    ``parse_trace`` reads back), what it does to an engine (:meth:`apply`), its log kind,
    and whether it can make or end assignments (the log records which)."""

    KIND: ClassVar[str]
    RULES: ClassVar[tuple[str, ...]]
    ASSIGNS: ClassVar[bool] = False

    @classmethod
    @abstractmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        """From the rule's transformed children (``maybe_placeholders``: None if absent)."""

    @abstractmethod
    def render(self) -> str: ...

    @abstractmethod
    def apply(self, engine: Engine) -> StepResult: ...


def source_text(op: Op) -> str:
    """The operation as its file wrote it. A long trace's reader leaves ``text`` empty
    where it equals the canonical :meth:`Step.render` (a million lines would otherwise
    keep a second copy of the file; issue 28)."""
    if op.text or not isinstance(op, Step):
        return op.text
    return op.render()


def _kvs(x: Any) -> tuple[tuple[str, str], ...]:
    return tuple(x) if x else ()


def _value(v: str) -> str:
    return json.dumps(v, ensure_ascii=False)


def kvs_text(v: tuple[tuple[str, str], ...]) -> str:
    return ", ".join(f"{k}={_value(x)}" for k, x in v)


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(float(x))


@dataclass(frozen=True, slots=True)
class Start(Step):
    """``start k=v, ...``: the root instantiated with values for its keys."""

    values: tuple[tuple[str, str], ...]
    KIND: ClassVar[str] = "start"
    RULES: ClassVar[tuple[str, ...]] = ("start_stmt",)

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(_kvs(c[0]))

    def render(self) -> str:
        return f"start {kvs_text(self.values)}".rstrip()

    def apply(self, engine: Engine) -> StepResult:
        return engine.start(dict(self.values))


@dataclass(frozen=True, slots=True)
class Assign(Step):
    """``assign A to G[n] [as ROLE]``: an assignment of an instance goal to an agent."""

    agent: str
    goal: str
    role: str | None = None
    KIND: ClassVar[str] = "assign"
    RULES: ClassVar[tuple[str, ...]] = ("assign",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]), str(c[1]), str(c[2]) if c[2] is not None else None)

    def render(self) -> str:
        return f"assign {self.agent} to {self.goal}" + (f" as {self.role}" if self.role else "")

    def apply(self, engine: Engine) -> StepResult:
        return engine.assign(self.agent, self.goal, self.role)


@dataclass(frozen=True, slots=True)
class Unassign(Step):
    """``unassign A from G[n]``: the assignment withdrawn."""

    agent: str
    goal: str
    KIND: ClassVar[str] = "unassign"
    RULES: ClassVar[tuple[str, ...]] = ("unassign",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]), str(c[1]))

    def render(self) -> str:
        return f"unassign {self.agent} from {self.goal}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.unassign(self.agent, self.goal)


@dataclass(frozen=True, slots=True)
class Event(Step):
    """``event NAME[(k=v, ...)] by G[n]``: an event raised by an active instance."""

    name: str
    values: tuple[tuple[str, str], ...]
    by: str
    KIND: ClassVar[str] = "event"
    RULES: ClassVar[tuple[str, ...]] = ("event",)

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]), _kvs(c[1]), str(c[2]))

    def render(self) -> str:
        if self.values:
            return f"event {self.name}({kvs_text(self.values)}) by {self.by}"
        return f"event {self.name} by {self.by}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.event(self.name, dict(self.values), self.by)


@dataclass(frozen=True, slots=True)
class Achieve(Step):
    """``achieve G[n]``: an active instance achieved."""

    goal: str
    KIND: ClassVar[str] = "achieve"
    RULES: ClassVar[tuple[str, ...]] = ("achieve",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]))

    def render(self) -> str:
        return f"achieve {self.goal}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.achieve(self.goal)


@dataclass(frozen=True, slots=True)
class Fail(Step):
    """``fail G[n]``: an active instance failed."""

    goal: str
    KIND: ClassVar[str] = "fail"
    RULES: ClassVar[tuple[str, ...]] = ("fail",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]))

    def render(self) -> str:
        return f"fail {self.goal}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.fail(self.goal)


@dataclass(frozen=True, slots=True)
class Modify(Step):
    """``modify G[n] k=v, ...``: a goal modification (Def. 5.2, Eqs. 5.6-5.7)."""

    goal: str
    values: tuple[tuple[str, str], ...]
    KIND: ClassVar[str] = "modify"
    RULES: ClassVar[tuple[str, ...]] = ("modify",)

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]), _kvs(c[1]))

    def render(self) -> str:
        return f"modify {self.goal} {kvs_text(self.values)}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.modify(self.goal, dict(self.values))


@dataclass(frozen=True, slots=True)
class Create(Step):
    """``create Spec[(k=v, ...)] under G[n]``: a supervisor create."""

    spec: str
    values: tuple[tuple[str, str], ...]
    under: str
    KIND: ClassVar[str] = "create"
    RULES: ClassVar[tuple[str, ...]] = ("create",)

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]), _kvs(c[1]), str(c[2]))

    def render(self) -> str:
        if self.values:
            return f"create {self.spec}({kvs_text(self.values)}) under {self.under}"
        return f"create {self.spec} under {self.under}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.create(self.spec, dict(self.values), self.under)


@dataclass(frozen=True, slots=True)
class Remove(Step):
    """``remove G[n]``: a supervisor remove (with its live descendants)."""

    goal: str
    KIND: ClassVar[str] = "remove"
    RULES: ClassVar[tuple[str, ...]] = ("remove",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]))

    def render(self) -> str:
        return f"remove {self.goal}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.remove(self.goal)


@dataclass(frozen=True, slots=True)
class AddAgent(Step):
    """``add agent N [: TYPE] [{...}]``: an agent joins the organization."""

    name: str
    type: str | None
    possesses: tuple[tuple[str, float], ...] = ()
    has: tuple[tuple[str, float], ...] = ()
    KIND: ClassVar[str] = "add-agent"
    RULES: ClassVar[tuple[str, ...]] = ("add_agent",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        pos: list[tuple[str, float]] = []
        has: list[tuple[str, float]] = []
        for kind, items in c[2] or []:
            (pos if kind == "possesses" else has).extend(items)
        return cls(str(c[0]), str(c[1]) if c[1] is not None else None, tuple(pos), tuple(has))

    def render(self) -> str:
        head = f"add agent {self.name}" + (f" : {self.type}" if self.type else "")
        clauses = [f"{kind} " + ", ".join(f"{k} = {_num(v)}" for k, v in items)
                   for kind, items in (("possesses", self.possesses), ("has", self.has))
                   if items]
        return head + (" { " + " ".join(clauses) + " }" if clauses else "")

    def apply(self, engine: Engine) -> StepResult:
        return engine.add_agent(self.name, self.type, dict(self.possesses), dict(self.has))


@dataclass(frozen=True, slots=True)
class RemoveAgent(Step):
    """``remove agent N``: an agent leaves (its goals are reorganized)."""

    name: str
    KIND: ClassVar[str] = "remove-agent"
    RULES: ClassVar[tuple[str, ...]] = ("remove_agent",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]))

    def render(self) -> str:
        return f"remove agent {self.name}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.remove_agent(self.name)


@dataclass(frozen=True, slots=True)
class SetValue(Step):
    """``set A possesses|has X = n``: a capability score or attribute value changes."""

    agent: str
    kind: str  # possesses | has
    key: str
    value: float
    KIND: ClassVar[str] = "set"
    RULES: ClassVar[tuple[str, ...]] = ("set_stmt",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]), str(c[1]), str(c[2]), float(c[3]))

    def render(self) -> str:
        return f"set {self.agent} {self.kind} {self.key} = {_num(self.value)}"

    def apply(self, engine: Engine) -> StepResult:
        return engine.set_value(self.agent, self.kind, self.key, self.value)


@dataclass(frozen=True, slots=True)
class Allocate(Step):
    """``allocate [with ALG] [seed S]``: an allocation of the unassigned active leaves."""

    algorithm: str = "greedy"
    seed: int | None = None
    KIND: ClassVar[str] = "allocate"
    RULES: ClassVar[tuple[str, ...]] = ("allocate",)
    ASSIGNS: ClassVar[bool] = True

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]) if c[0] is not None else "greedy",
                   int(c[1]) if c[1] is not None else None)

    def render(self) -> str:
        return f"allocate with {self.algorithm}" + \
            (f" seed {self.seed}" if self.seed is not None else "")

    def apply(self, engine: Engine) -> StepResult:
        return engine.allocate(self.algorithm, self.seed)


@dataclass(frozen=True, slots=True)
class Reorganize(Step):
    """``reorganize with ALG | off``: reallocation after every step, or not."""

    algorithm: str | None  # None: off
    KIND: ClassVar[str] = "reorganize"
    RULES: ClassVar[tuple[str, ...]] = ("reorganize_with", "reorganize_off")

    @classmethod
    def build(cls, rule: str, c: list[Any]) -> Step:
        return cls(str(c[0]) if rule == "reorganize_with" else None)

    def render(self) -> str:
        return f"reorganize with {self.algorithm}" if self.algorithm else "reorganize off"

    def apply(self, engine: Engine) -> StepResult:
        from gmodsctl.allocate import ALGORITHMS  # allocation loads only when used

        alg = self.algorithm
        if alg is not None and alg not in ALGORITHMS:
            raise Refused(f"unknown algorithm '{alg}' (choose from {', '.join(ALGORITHMS)})")
        engine.reorganize = alg
        res = StepResult()
        res.messages.append(f"reorganization {'with ' + alg if alg else 'off'}")
        return res


@dataclass(frozen=True, slots=True)
class Expect(Op):
    """kind: value | state | notified | not-notified | count | assigned | unassigned |
    constraints."""

    kind: str
    subject: str = ""
    key: str = ""
    cmp: str = "=="
    value: str = ""


@dataclass(frozen=True, slots=True)
class ExpectRefused(Op):
    """The operation must be refused (and so change nothing)."""

    op: Op


Operation = (Start | Assign | Unassign | Event | Achieve | Fail | Modify | Create | Remove
             | AddAgent | RemoveAgent | SetValue | Allocate | Reorganize)
"""The operations that change a run (not expectations, not header lines), for ``match``
statements that want mypy's exhaustiveness check (``assert_never``)."""
OPERATIONS: tuple[type[Step], ...] = (Start, Assign, Unassign, Event, Achieve, Fail, Modify,
                                      Create, Remove, AddAgent, RemoveAgent, SetValue,
                                      Allocate, Reorganize)
BY_RULE: dict[str, type[Step]] = {rule: cls for cls in OPERATIONS for rule in cls.RULES}
"""Grammar rule -> operation class (the trace parser dispatches on it)."""


@dataclass(frozen=True, slots=True)
class Trace:
    """A parsed trace: its file and operations."""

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
