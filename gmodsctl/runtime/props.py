"""State predicates of properties (docs/properties.md), evaluated on the running
interpreter. The property checker (``verifier.props``) and ``expect property`` in traces
both call :func:`state_holds`, so a counterexample is judged by the code that replays it.

Values are compared only by equality (as the rules of Ch. 5 compare them); a key an
instance lacks has no value and equals nothing.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import field
from typing import TYPE_CHECKING, Any

from gmodsctl._dataclass import dataclass
from gmodsctl.czm.goodness import zero_case
from gmodsctl.czm.scalar import EvalError
from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.model.types import read as read_typed
from gmodsctl.runtime.instance import FINAL, Instance, State

if TYPE_CHECKING:
    from gmodsctl.runtime.engine import Engine


class PropertyError(Exception):
    """A property that cannot be evaluated (``check`` reports these first)."""


@dataclass
class Vacuity:
    """Which implications had a true antecedent somewhere (by node identity)."""

    implications: dict[int, E.Binary] = field(default_factory=dict)
    fired: set[int] = field(default_factory=set)

    @classmethod
    def of(cls, body: E.Expr) -> Vacuity:
        return cls({id(n): n for n in E.walk(body)
                    if isinstance(n, E.Binary) and n.op == "=>"})

    @property
    def vacuous(self) -> bool:
        """Some implication's antecedent never held: that part was never tested."""
        return any(k not in self.fired for k in self.implications)

    def idle(self) -> list[E.Binary]:
        return [n for k, n in self.implications.items() if k not in self.fired]


def in_state(inst: Instance, state: str) -> bool:
    if state == "live":
        return inst.state not in FINAL
    if state == "final":
        return inst.state in FINAL
    return inst.state.value == state


def domain(engine: Engine, name: str) -> list[Instance]:
    """The instances a quantifier ranges over, in creation order (final ones included)."""
    if name == "goals":
        return list(engine.instances.values())
    if name == "leaves":
        m = engine.model
        return [i for i in engine.instances.values() if m.is_leaf(i.spec)]
    return list(engine.by_spec.get(name, ()))


def capable(engine: Engine, inst: Instance) -> bool:
    """Some agent has goodness > 0 for some role achieving the instance's spec goal, given
    its current assignments (Def. 4.12)."""
    for role in engine.model.roles_achieving(inst.spec):
        for agent in engine.org.agents:
            try:
                if engine.score(agent, role.name, inst.id).value > 0:
                    return True
            except EvalError:
                continue
    return False


def uncovered(m: Model, agents: Iterable[tuple[dict[str, float], dict[str, float]]],
            lost_capability: str | None = None) -> list[str]:
    """The leaf spec goals no remaining agent could achieve: for every role achieving the
    leaf, the agent lacks a required capability or a needed attribute (Constraint 4.13's
    static zero-cases). ``agents`` are (possesses, has) pairs."""
    pool = [({c: v for c, v in pos.items() if c != lost_capability}, has)
            for pos, has in agents]
    out = []
    for g in m.goals:
        if not m.is_leaf(g.name):
            continue
        if not any(zero_case(m, r, g.name, pos, has) is None
                   for r in m.roles_achieving(g.name) for pos, has in pool):
            out.append(g.name)
    return out


class Evaluator:
    """Evaluates one property's state predicate on an engine's current state."""

    def __init__(self, engine: Engine, vacuity: Vacuity | None = None) -> None:
        self.e = engine
        self.vacuity = vacuity

    def holds(self, body: E.Expr) -> bool:
        return bool(self.value(body, {}))

    def value(self, x: E.Expr, env: dict[str, Instance | None]) -> Any:
        match x:
            case E.Num(value=v):
                return v
            case E.Str(value=s):
                return s
            case E.Ref(path=(name,)):
                if name in env:
                    return env[name]
                raise PropertyError(f"unknown name '{name}'")
            case E.Ref(path=(name, key)):
                inst = env.get(name)
                if inst is None or key not in inst.values:
                    return None
                text = inst.values[key]
                typed = self.e.model.typed_params.get((inst.spec, key)) \
                    if self.e.model.typed_params else None
                if typed is None:
                    return text
                try:      # a typed key reads as its number or truth value (issue 26)
                    return read_typed(typed, text)
                except ValueError:
                    return None     # a value the key's type refuses (a lenient run)
            case E.Is(subject=E.Ref(path=(name,)), state=st) if name not in env:
                return any(in_state(i, st) for i in self.e.by_spec.get(name, ()))
            case E.Is(subject=s, state=st):
                inst = self.value(s, env)
                return inst is not None and in_state(inst, st)
            case E.Count(collection=spec):
                return sum(1 for i in self.e.by_spec.get(spec, ()) if i.live)
            case E.CountOf(operand=E.Is(subject=E.Ref(path=(name,)), state=st)) \
                    if name not in env:
                return sum(1 for i in self.e.by_spec.get(name, ()) if in_state(i, st))
            case E.CountOf(operand=o):
                got = self.value(o, env)
                if isinstance(got, frozenset):
                    return len(got)
                return 1 if got else 0
            case E.Call(fn="parent", args=(a,)):
                inst = self.value(a, env)
                return inst.parent if inst is not None else None
            case E.Call(fn="assigned", args=(a,)):
                inst = self.value(a, env)
                if inst is None:
                    return frozenset()
                return frozenset(x.agent for x in self.e.assigned_to(inst.id))
            case E.Call(fn="capable", args=(a,)):
                inst = self.value(a, env)
                return inst is not None and capable(self.e, inst)
            case E.Not(operand=o):
                return not self.value(o, env)
            case E.Neg(operand=o):
                return -self.value(o, env)
            case E.If(cond=c, then=t, orelse=o):
                return self.value(t if self.value(c, env) else o, env)
            case E.Quant(kind=kind, vars=names, domain=d, body=b):
                insts = domain(self.e, d)
                found = (self.value(b, env2) for env2 in _bindings(env, names, insts))
                return all(found) if kind == "forall" else any(found)
            case E.Binary(op=op, left=a, right=b):
                return self.binary(x, op, a, b, env)
        raise PropertyError(f"not a property expression: {type(x).__name__}")

    def culprit(self, body: E.Expr, want: bool) -> str | None:
        """For a quantified body whose value is not ``want``: the first binding that makes
        it so (``a = PatrolArea[1], b = PatrolArea[2]``) - what a failing expect shows."""
        if not isinstance(body, E.Quant):
            return None
        insts = domain(self.e, body.domain)
        for env in _bindings({}, body.vars, insts):
            if bool(self.value(body.body, env)) != want:
                return ", ".join(f"{k} = {v.id if v is not None else 'none'}"
                                 for k, v in env.items())
        return None

    def binary(self, x: E.Binary, op: str, a: E.Expr, b: E.Expr,
               env: dict[str, Instance | None]) -> Any:
        if op == "and":
            return bool(self.value(a, env)) and bool(self.value(b, env))
        if op == "or":
            return bool(self.value(a, env)) or bool(self.value(b, env))
        if op == "=>":
            if not self.value(a, env):
                return True
            if self.vacuity is not None:
                self.vacuity.fired.add(id(x))
            return bool(self.value(b, env))
        left, right = self.value(a, env), self.value(b, env)
        if op == "==":
            return _eq(left, right)
        if op == "!=":
            return not _eq(left, right)
        if left is None or right is None:
            return False
        return _ARITH[op](left, right)


def _eq(a: Any, b: Any) -> bool:
    """Equality of values (no value equals nothing), of instances (identity), numbers."""
    if a is None or b is None:
        return False
    if isinstance(a, Instance) or isinstance(b, Instance):
        return a is b
    return bool(a == b)


_ARITH: dict[str, Any] = {
    "<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b, "+": lambda a, b: a + b, "-": lambda a, b: a - b,
    "*": lambda a, b: a * b, "/": lambda a, b: a / b if b != 0 else 0.0}


def _bindings(env: dict[str, Instance | None], names: tuple[str, ...],
              insts: list[Instance]) -> Iterator[dict[str, Instance | None]]:
    """Every assignment of instances to the variables (each ranges over all of them)."""
    if not names:
        yield env
        return
    for inst in insts:
        yield from _bindings({**env, names[0]: inst}, names[1:], insts)


def state_holds(prop: Property, engine: Engine, vacuity: Vacuity | None = None) -> bool:
    """The state condition of a property in the engine's current state: P for ``always P``
    and ``possible P``, not P for ``never P``; for ``robust``, that every leaf spec goal
    has an agent that could achieve it (what must survive every loss)."""
    if prop.kind == "robust":
        agents = [(a.possesses, a.has) for a in engine.org.agents.values()]
        return not uncovered(engine.model, agents, prop.lose_capability)
    assert prop.body is not None
    got = Evaluator(engine, vacuity).holds(prop.body)
    return not got if prop.kind == "never" else got


def mentions_organization(prop: Property) -> bool:
    """Whether the property reads assignments or capability (the checker then lets the
    environment assign, unassign and remove agents)."""
    if prop.body is None:
        return False
    return any(isinstance(n, E.Call) and n.fn in ("assigned", "capable")
               for n in E.walk(prop.body))


__all__ = ["Evaluator", "PropertyError", "State", "Vacuity", "uncovered", "state_holds"]
