"""The GMoDS specification model (§3.2.1, §5.3.2.1) and the whole parsed model.

Functions 3.1-3.4 (parent, ancestor, children, descendant) and 5.1-5.3 (params,
triggers) are methods here, so every phase uses the same definitions.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import field
from functools import cached_property
from typing import TYPE_CHECKING, Literal

from gmodsctl._dataclass import dataclass
from gmodsctl.model.span import Meta, Span, span_field
from gmodsctl.model.types import ParamType

if TYPE_CHECKING:
    import networkx as nx

    from gmodsctl.model.org import Agent, AgentType, Attribute, Named, Pmf, Role, Table
    from gmodsctl.model.prop import Property

Decomposition = Literal["and", "or"]


@dataclass(frozen=True, slots=True)
class Param:
    """A specification parameter (Def. 5.4): a string, optionally with a finite domain,
    or typed (``number``/``int`` with an optional closed range, ``bool``; issue 26 and
    :mod:`gmodsctl.model.types`)."""

    name: str
    domain: tuple[str, ...] | None = None
    span: Span = span_field()
    meta: Meta = ()
    type: ParamType = "string"
    range: tuple[float, float] | None = None

    @property
    def numeric(self) -> bool:
        return self.type in ("number", "int")


@dataclass(frozen=True, slots=True)
class SpecGoal:
    """A specification goal (Def. 3.1). ``children`` are names, in source order."""

    name: str
    params: tuple[Param, ...] = ()
    decomposition: Decomposition | None = None
    parent: str | None = None
    children: tuple[str, ...] = ()
    span: Span = span_field()
    meta: Meta = ()
    keys: tuple[str, ...] = field(init=False, repr=False, compare=False, default=())
    """The parameter names, in order (computed once: the interpreter reads them on
    every instantiation)."""

    def __post_init__(self) -> None:
        if self.params:     # (a list, not a generator: 10,000 goals are made per parse)
            object.__setattr__(self, "keys", tuple([p.name for p in self.params]))

    @property
    def checked_params(self) -> bool:
        """Some key has a domain or a type: values must be checked (issue 26)."""
        return any(p.domain is not None or p.type != "string" for p in self.params)

    def param(self, key: str) -> Param | None:
        for p in self.params:
            if p.name == key:
                return p
        return None


@dataclass(frozen=True, slots=True)
class Trigger:
    """A specification trigger <e, g1, g2> with its parameter group (Defs. 3.2, 5.5).

    ``positive`` triggers create a target instance; negative ones remove matching ones.
    """

    event: str
    keys: tuple[str, ...]
    source: str
    target: str
    positive: bool = True
    span: Span = span_field()
    source_span: Span = span_field()
    target_span: Span = span_field()
    meta: Meta = ()
    event_span: Span = span_field()
    key_spans: tuple[Span, ...] = field(default=(), compare=False, hash=False, repr=False)
    """Where the event name and each key are written: quick fixes edit them."""

    @property
    def arrow(self) -> str:
        return "->" if self.positive else "-x"


@dataclass(frozen=True, slots=True)
class Precedes:
    """``before precedes after``: ``after`` is not ready until ``before`` is achieved (GMoDS)."""

    before: str
    after: str
    span: Span = span_field()
    after_span: Span = span_field()


@dataclass(frozen=True)
class Model:
    """A whole ``.gmods`` file: spec model plus organization (OMACS/CzM) model.

    Declarations are kept in source order, duplicates included, so the checker can
    report them; the lookup helpers use the first declaration of each name.
    """

    name: str
    title: str | None = None
    goals: tuple[SpecGoal, ...] = ()
    triggers: tuple[Trigger, ...] = ()
    precedes: tuple[Precedes, ...] = ()
    capabilities: tuple[Named, ...] = ()
    attributes: tuple[Attribute, ...] = ()
    characteristics: tuple[Named, ...] = ()
    tables: tuple[Table, ...] = ()
    pmfs: tuple[Pmf, ...] = ()
    roles: tuple[Role, ...] = ()
    agent_types: tuple[AgentType, ...] = ()
    agents: tuple[Agent, ...] = ()
    properties: tuple[Property, ...] = ()
    span: Span = span_field()
    meta: Meta = ()

    # ---- lookups -------------------------------------------------------------------
    @cached_property
    def goal_index(self) -> dict[str, SpecGoal]:
        out: dict[str, SpecGoal] = {}
        for g in self.goals:
            out.setdefault(g.name, g)
        return out

    @cached_property
    def typed_params(self) -> dict[tuple[str, str], Param]:
        """(spec goal, key) -> its parameter, for keys with a type other than string:
        what expressions read as numbers or truth values (issue 26)."""
        return {(g.name, p.name): p for g in self.goals for p in g.params
                if p.type != "string"}

    @cached_property
    def checked_subtrees(self) -> frozenset[str]:
        """Spec goals with a key whose values are checked (a domain or a type) in their
        subtree: only operations there pay for checking propagated values (issue 26)."""
        out: set[str] = set()
        for g in self.goals:
            if g.checked_params:
                out.add(g.name)
                out.update(self.ancestors(g.name))
        return frozenset(out)

    def goal(self, name: str) -> SpecGoal:
        return self.goal_index[name]

    @property
    def root(self) -> SpecGoal | None:
        return self.goals[0] if self.goals else None

    # ---- Functions 3.1-3.4 -----------------------------------------------------------
    def parent(self, name: str) -> str | None:
        return self.goal_index[name].parent

    def ancestors(self, name: str) -> Iterator[str]:
        """Proper ancestors, nearest first (Function 3.2)."""
        p = self.goal_index[name].parent
        while p is not None:
            yield p
            p = self.goal_index[p].parent

    def children(self, name: str) -> tuple[str, ...]:
        return self.goal_index[name].children

    def descendants(self, name: str) -> list[str]:
        """Proper descendants, pre-order (Function 3.4)."""
        out: list[str] = []
        stack = list(reversed(self.goal_index[name].children))
        while stack:
            g = stack.pop()
            out.append(g)
            stack.extend(reversed(self.goal_index[g].children))
        return out

    def is_leaf(self, name: str) -> bool:
        return not self.goal_index[name].children

    # ---- Functions 5.1-5.3 -----------------------------------------------------------
    def params(self, name: str) -> tuple[str, ...]:
        return self.goal_index[name].keys

    @cached_property
    def triggers_to(self) -> dict[str, tuple[Trigger, ...]]:
        """Positive triggers by target (Function 5.3's set of triggers to a goal)."""
        out: dict[str, list[Trigger]] = {}
        for t in self.triggers:
            if t.positive:
                out.setdefault(t.target, []).append(t)
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def triggers_into(self) -> dict[str, tuple[Trigger, ...]]:
        """Every trigger by target, positive and negative."""
        out: dict[str, list[Trigger]] = {}
        for t in self.triggers:
            out.setdefault(t.target, []).append(t)
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def goals_named(self) -> dict[str, tuple[SpecGoal, ...]]:
        """Every spec goal by name, duplicates included (goal_index keeps the first)."""
        out: dict[str, list[SpecGoal]] = {}
        for g in self.goals:
            out.setdefault(g.name, []).append(g)
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def triggers_from(self) -> dict[str, tuple[Trigger, ...]]:
        out: dict[str, list[Trigger]] = {}
        for t in self.triggers:
            out.setdefault(t.source, []).append(t)
        return {k: tuple(v) for k, v in out.items()}

    def taken_keys(self, t: Trigger) -> tuple[str, ...]:
        """The keys of trigger t that its target takes: params(t) ∩ params(target).

        A key the target lacks is carried by the event and ignored by the new instance
        (``trigger-key-ignored``); reading triggers(g) (Function 5.8) as the whole
        parameter group would make C5.4 demand a value for a key g does not have."""
        target = self.goal_index.get(t.target)
        if target is None:
            return t.keys
        have = set(target.keys)
        return tuple(k for k in t.keys if k in have)

    def event_triggers(self, event: str, source: str) -> tuple[Trigger, ...]:
        """Every trigger one occurrence of ``event`` raised by a ``source`` instance fires
        (positive and negative alike, as the GMoDS runtime does)."""
        got = self._event_index.get((event, source))
        if got is None:
            got = tuple(t for t in self.triggers_from.get(source, ()) if t.event == event)
            self._event_index[(event, source)] = got
        return got

    @cached_property
    def _event_index(self) -> dict[tuple[str, str], tuple[Trigger, ...]]:
        """event_triggers, memoised (the interpreter asks on every event)."""
        return {}

    def event_keys(self, event: str, source: str) -> tuple[str, ...]:
        """The keys one occurrence of the event carries: the union of its triggers' keys,
        in declaration order (memoised: the interpreter asks on every event)."""
        got = self._event_keys.get((event, source))
        if got is None:
            out: dict[str, None] = {}
            for t in self.event_triggers(event, source):
                out.update(dict.fromkeys(t.keys))
            got = self._event_keys[(event, source)] = tuple(out)
        return got

    @cached_property
    def _event_keys(self) -> dict[tuple[str, str], tuple[str, ...]]:
        return {}

    def events_from(self, source: str) -> tuple[str, ...]:
        """The event names a ``source`` instance can raise, in declaration order."""
        return tuple(dict.fromkeys(t.event for t in self.triggers_from.get(source, ())))

    def is_triggered(self, name: str) -> bool:
        """A goal with a positive trigger is created by events, not with its parent."""
        return name in self.triggers_to

    def common_ancestor(self, a: str, b: str) -> str | None:
        """The closest common ancestor-or-self of two spec goals."""
        up = {a, *self.ancestors(a)}
        for g in (b, *self.ancestors(b)):
            if g in up:
                return g
        return None

    @cached_property
    def tree(self) -> nx.DiGraph:
        """The goal tree as a networkx graph (edges parent -> child)."""
        import networkx as nx

        graph = nx.DiGraph()
        for g in self.goals:
            graph.add_node(g.name)
            if g.parent is not None:
                graph.add_edge(g.parent, g.name)
        return graph

    # ---- organization lookups ------------------------------------------------------
    @cached_property
    def role_index(self) -> dict[str, Role]:
        out: dict[str, Role] = {}
        for r in self.roles:
            out.setdefault(r.name, r)
        return out

    @cached_property
    def pmf_index(self) -> dict[str, Pmf]:
        out: dict[str, Pmf] = {}
        for p in self.pmfs:
            out.setdefault(p.name, p)
        return out

    @cached_property
    def table_index(self) -> dict[str, Table]:
        out: dict[str, Table] = {}
        for t in self.tables:
            out.setdefault(t.name, t)
        return out

    @cached_property
    def attribute_index(self) -> dict[str, Attribute]:
        out: dict[str, Attribute] = {}
        for a in self.attributes:
            out.setdefault(a.name, a)
        return out

    @cached_property
    def agent_type_index(self) -> dict[str, AgentType]:
        out: dict[str, AgentType] = {}
        for t in self.agent_types:
            out.setdefault(t.name, t)
        return out

    @cached_property
    def achieved(self) -> frozenset[str]:
        """The goal names some role achieves."""
        return frozenset(g for r in self.roles for g in r.achieves)

    @cached_property
    def assignable(self) -> tuple[SpecGoal, ...]:
        """The declared goals some role achieves, by name: what an assignment can be for
        (the goals ``sum(a in assignments, ...)`` reads)."""
        return tuple(self.goal_index[g] for g in sorted(self.achieved) if g in self.goal_index)

    @cached_property
    def capability_names(self) -> frozenset[str]:
        return frozenset(c.name for c in self.capabilities)

    @cached_property
    def characteristic_names(self) -> frozenset[str]:
        return frozenset(c.name for c in self.characteristics)

    def adopt(self, old: Model) -> None:
        """Take ``old``'s derived indexes whose inputs are this model's very objects (the
        incremental parser keeps unchanged declarations): an edit of one role then does
        not rebuild the trigger indexes of 10,000 goals. Each index is a pure function of
        the fields named in ``_DERIVED``."""
        same: dict[str, bool] = {}
        mine, theirs = self.__dict__, old.__dict__
        for prop, fields in _DERIVED:
            if prop not in theirs or prop in mine:
                continue
            ok = True
            for f in fields:
                got = same.get(f)
                if got is None:
                    a, b = getattr(self, f), getattr(old, f)
                    got = same[f] = a is b or (
                        len(a) == len(b) and all(x is y for x, y in zip(a, b, strict=True)))
                if not got:
                    ok = False
                    break
            if ok:
                mine[prop] = theirs[prop]

    def roles_achieving(self, goal: str) -> list[Role]:
        return list(self.roles_by_goal.get(goal, ()))

    @cached_property
    def roles_by_goal(self) -> dict[str, tuple[Role, ...]]:
        """The roles that achieve each goal, in declaration order, each role once (a
        look-up per goal instead of a scan of every role: the page and the runtime ask
        it for every goal)."""
        out: dict[str, list[Role]] = {}
        for r in self.roles:
            for g in dict.fromkeys(r.achieves):
                out.setdefault(g, []).append(r)
        return {k: tuple(v) for k, v in out.items()}

    @cached_property
    def precedes_by_goal(self) -> tuple[dict[str, tuple[str, ...]], dict[str, tuple[str, ...]]]:
        """``precedes`` by goal: the goals before each goal, and the goals after it, in
        declaration order."""
        before: dict[str, list[str]] = {}
        after: dict[str, list[str]] = {}
        for p in self.precedes:
            before.setdefault(p.after, []).append(p.before)
            after.setdefault(p.before, []).append(p.after)
        return ({k: tuple(v) for k, v in before.items()},
                {k: tuple(v) for k, v in after.items()})

    def agent_possesses(self, agent: Agent) -> dict[str, float]:
        """possesses(a, c): the agent's own scores over its type's."""
        base = self.agent_type_index.get(agent.type or "")
        out = dict(base.possesses) if base else {}
        out.update(agent.possesses)
        return out

    def agent_has(self, agent: Agent) -> dict[str, float]:
        """has(a, x) (Def. 4.2): the agent's own values over its type's."""
        base = self.agent_type_index.get(agent.type or "")
        out = dict(base.has) if base else {}
        out.update(agent.has)
        return out

    def pmf_closure(self, pmf: str) -> list[str]:
        """utilizes+ of a PMF (Def. 4.8), without the PMF itself; cycle-safe."""
        seen: list[str] = []
        stack = list(self.pmf_index[pmf].utilizes) if pmf in self.pmf_index else []
        while stack:
            p = stack.pop()
            if p in seen or p not in self.pmf_index:
                continue
            seen.append(p)
            stack.extend(self.pmf_index[p].utilizes)
        return seen


_DERIVED: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("goal_index", ("goals",)), ("typed_params", ("goals",)),
    ("checked_subtrees", ("goals",)),
    ("triggers_to", ("triggers",)), ("triggers_from", ("triggers",)),
    ("triggers_into", ("triggers",)), ("goals_named", ("goals",)),
    ("_event_index", ("triggers",)), ("_event_keys", ("triggers",)),
    ("role_index", ("roles",)), ("pmf_index", ("pmfs",)), ("table_index", ("tables",)),
    ("attribute_index", ("attributes",)), ("agent_type_index", ("agent_types",)),
    ("achieved", ("roles",)), ("assignable", ("roles", "goals")),
    ("roles_by_goal", ("roles",)), ("precedes_by_goal", ("precedes",)),
    ("capability_names", ("capabilities",)), ("characteristic_names", ("characteristics",)),
)
"""Model's cached indexes and the fields each is computed from (``Model.adopt``)."""
