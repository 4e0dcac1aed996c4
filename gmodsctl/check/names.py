"""Name rules: duplicates, unknown references, clashes, roots and decompositions."""

from __future__ import annotations

from collections.abc import Container, Iterable, Iterator
from typing import Any

from gmodsctl.check.incremental import Each, Key, Part, Whole, run_parts
from gmodsctl.check.rules import diag, replace_name
from gmodsctl.model import Model, Role, SpecGoal, Trigger
from gmodsctl.model.span import Span
from gmodsctl.model.suggest import did_you_mean
from gmodsctl.report.diagnostics import Diagnostic


def _dups(kind: str, items: Iterable[tuple[str, Span]]) -> Iterator[Diagnostic]:
    seen: dict[str, Span] = {}
    for name, span in items:
        if name in seen:
            first = seen[name]
            yield diag("duplicate", f"{kind} '{name}' is declared twice "
                       f"(first at line {first.line})", span)
        else:
            seen[name] = span


def _goal_dups(m: Model) -> Iterator[Diagnostic]:
    yield from _dups("goal", ((g.name, g.span) for g in m.goals))


def _param_dups(m: Model, g: SpecGoal) -> Iterator[Diagnostic]:
    keys = g.keys
    if len(keys) < 2 or len(set(keys)) == len(keys):
        return          # (no duplicate: 10,000 goals are asked on every whole run)
    yield from _dups(f"parameter of goal '{g.name}'", ((p.name, p.span) for p in g.params))


def _org_dups(m: Model) -> Iterator[Diagnostic]:
    yield from _dups("capability", ((c.name, c.span) for c in m.capabilities))
    yield from _dups("attribute", ((a.name, a.span) for a in m.attributes))
    yield from _dups("characteristic", ((c.name, c.span) for c in m.characteristics))
    yield from _dups("table", ((t.name, t.span) for t in m.tables))
    for t in m.tables:
        yield from _dups(f"key of table '{t.name}'", ((repr(k), t.span) for k, _ in t.entries))
    yield from _dups("pmf", ((p.name, p.span) for p in m.pmfs))
    yield from _dups("role", ((r.name, r.span) for r in m.roles))
    yield from _dups("agent type", ((t.name, t.span) for t in m.agent_types))
    yield from _dups("agent", ((a.name, a.span) for a in m.agents))
    caps = m.capability_names
    for a in m.attributes:
        if a.name in caps:
            yield diag("name-clash", f"'{a.name}' is both a capability and an attribute; "
                       f"agent.{a.name} would be ambiguous", a.span)


def _roots(m: Model) -> Iterator[Diagnostic]:
    roots = [g for g in m.goals if g.parent is None]
    for extra in roots[1:]:
        yield diag("root", f"goal '{extra.name}' is a second top-level goal "
                   f"(the root is '{roots[0].name}')", extra.span)


def _decomposition(m: Model, g: SpecGoal) -> Iterator[Diagnostic]:
    if g.children and g.decomposition is None:
        yield diag("decomposition-missing",
                   f"goal '{g.name}' has subgoals but says neither 'and' nor 'or'", g.span)
    if not g.children and g.decomposition is not None:
        yield diag("decomposition-on-leaf",
                   f"leaf goal '{g.name}' says '{g.decomposition}' but has no subgoals",
                   g.span)


def _none(m: Model, x: object) -> tuple[Key, ...]:
    return ()


_POOL = {"goal": "goal-names", "capability": "capability-names",
         "attribute": "attribute-names", "pmf": "pmf-names",
         "characteristic": "characteristic-names", "agent type": "type-names"}


def _unknown(m: Model, kind: str, name: str, span: Span, where: str) -> Diagnostic:
    """``unknown-name`` with the closest declared names of the kind (its pool)."""
    pool = {"goal": lambda: list(m.goal_index), "capability": lambda: sorted(
        m.capability_names), "attribute": lambda: list(m.attribute_index),
        "pmf": lambda: list(m.pmf_index), "characteristic": lambda: sorted(
            m.characteristic_names), "agent type": lambda: list(m.agent_type_index)}.get(
        kind, list)()
    return diag("unknown-name", f"unknown {kind} '{name}' in {where}"
                f"{did_you_mean(name, pool)}", span, fixes=replace_name(name, span, pool))


def _trigger_refs(m: Model, t: Trigger) -> Iterator[Diagnostic]:
    where = f"trigger '{t.event}'"
    goals = m.goal_index
    if t.source not in goals:
        yield _unknown(m, "goal", t.source, t.source_span, where)
    if t.target not in goals:
        yield _unknown(m, "goal", t.target, t.target_span, where)


def _trigger_reads(m: Model, t: Trigger) -> tuple[Key, ...]:
    """The goals it names; the goal names too when one is unknown (its suggestion)."""
    goals = m.goal_index
    if t.source in goals and t.target in goals:
        return (("goal", t.source), ("goal", t.target))
    return (("goal", t.source), ("goal", t.target), ("pool", "goal-names"))


def _trigger_dependents(m: Model, k: Key) -> Iterable[Trigger]:
    """The triggers naming goal X; on a change of the goal names, those naming one
    that is not declared (their suggestion)."""
    kind, name = k
    if kind == "goal":
        return (*m.triggers_from.get(name, ()), *m.triggers_into.get(name, ()))
    if k == ("pool", "goal-names"):
        goals = m.goal_index
        return [t for t in m.triggers if t.source not in goals or t.target not in goals]
    return ()


def _precedes_refs(m: Model) -> Iterator[Diagnostic]:
    goals = m.goal_index
    for p in m.precedes:
        for name, span in ((p.before, p.span), (p.after, p.after_span)):
            if name not in goals:
                yield _unknown(m, "goal", name, span, "precedes")


def _role_refs(m: Model, r: Role) -> Iterator[Diagnostic]:
    goals = m.goal_index
    caps = m.capability_names
    attrs = m.attribute_index
    chars = m.characteristic_names
    pmfs = m.pmf_index
    where = f"role '{r.name}'"
    clauses: tuple[tuple[str, str, Container[str]], ...] = (
        ("achieves", "goal", goals), ("requires", "capability", caps),
        ("needs", "attribute", attrs), ("uses", "pmf", pmfs))
    for clause, kind, known in clauses:
        for name in getattr(r, clause):
            if name not in known:
                yield _unknown(m, kind, name, r.span_of(clause, name), where)
    for ch, _ in r.contains:
        if ch not in chars:
            yield _unknown(m, "characteristic", ch, r.span, where)
    for gain in r.gains:
        if gain.name not in caps and gain.name not in attrs:
            yield _unknown(m, "capability or attribute", gain.name, gain.span, where)


def _role_reads(m: Model, r: Role) -> Iterator[Key]:
    goals = m.goal_index
    yield from (("goal", g) for g in r.achieves)
    if any(g not in goals for g in r.achieves):
        yield ("pool", "goal-names")
    yield from (("pool", n) for n in ("capability-names", "attribute-names", "pmf-names",
                                      "characteristic-names"))


def _org_refs(m: Model) -> Iterator[Diagnostic]:
    caps = m.capability_names
    attrs = m.attribute_index
    pmfs = m.pmf_index
    types = m.agent_type_index
    for pmf in m.pmfs:
        where = f"pmf '{pmf.name}'"
        if pmf.moderates not in attrs:
            yield _unknown(m, "attribute", pmf.moderates, pmf.span, where)
        for u in pmf.utilizes:
            if u not in pmfs:
                yield _unknown(m, "pmf", u, pmf.span, where)
    holders: list[tuple[str, tuple[tuple[str, float], ...], tuple[tuple[str, float], ...],
                        Span]] = []
    holders += [(f"agent type '{t.name}'", t.possesses, t.has, t.span) for t in m.agent_types]
    holders += [(f"agent '{a.name}'", a.possesses, a.has, a.span) for a in m.agents]
    for where, pos, has, span in holders:
        for c, _ in pos:
            if c not in caps:
                yield _unknown(m, "capability", c, span, where)
        for a, _ in has:
            if a not in attrs:
                yield _unknown(m, "attribute", a, span, where)
    for ag in m.agents:
        if ag.type is not None and ag.type not in types:
            yield _unknown(m, "agent type", ag.type, ag.type_span, f"agent '{ag.name}'")


_ORG = ("capabilities", "attributes", "characteristics", "tables", "pmfs", "roles",
        "agent_types", "agents")


def _name_span(x: Any) -> tuple[str, Span]:
    return (x.name, x.span)


def _tree_view(g: SpecGoal) -> tuple[str, str | None, Span]:
    return (g.name, g.parent, g.span)


PARTS: tuple[Part, ...] = (
    Whole(("goals",), _goal_dups, {"goals": _name_span}),
    Each("goals", _param_dups, _none),
    Whole(_ORG, _org_dups),
    Whole(("goals",), _roots, {"goals": _tree_view}),
    Each("goals", _decomposition, _none),
    Each("triggers", _trigger_refs, _trigger_reads, ("goal-names",),
         dependents=_trigger_dependents),
    Whole(("goals", "precedes"), _precedes_refs, {"goals": _name_span}),
    Each("roles", _role_refs, _role_reads, ("goal-names", "capability-names",
                                            "attribute-names", "pmf-names",
                                            "characteristic-names")),
    Whole(("capabilities", "attributes", "pmfs", "agent_types", "agents"), _org_refs),
)
"""Duplicates, roots and decompositions, then unknown references (Each parts check a
declaration at a time: incremental.py)."""


def check_names(m: Model) -> Iterator[Diagnostic]:
    yield from run_parts(PARTS, m)
