"""Name rules: duplicates, unknown references, clashes, roots and decompositions."""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from gmodsctl.check.rules import diag, replace_name
from gmodsctl.model import Model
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


def check_names(m: Model) -> Iterator[Diagnostic]:
    yield from _dups("goal", ((g.name, g.span) for g in m.goals))
    for g in m.goals:
        yield from _dups(f"parameter of goal '{g.name}'", ((p.name, p.span) for p in g.params))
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

    roots = [g for g in m.goals if g.parent is None]
    for extra in roots[1:]:
        yield diag("root", f"goal '{extra.name}' is a second top-level goal "
                   f"(the root is '{roots[0].name}')", extra.span)
    for g in m.goals:
        if g.children and g.decomposition is None:
            yield diag("decomposition-missing",
                       f"goal '{g.name}' has subgoals but says neither 'and' nor 'or'", g.span)
        if not g.children and g.decomposition is not None:
            yield diag("decomposition-on-leaf",
                       f"leaf goal '{g.name}' says '{g.decomposition}' but has no subgoals",
                       g.span)

    yield from _references(m)


def _references(m: Model) -> Iterator[Diagnostic]:
    goals = m.goal_index
    caps = m.capability_names
    attrs = m.attribute_index
    chars = m.characteristic_names
    pmfs = m.pmf_index
    types = m.agent_type_index

    known = {"goal": list(goals), "capability": sorted(caps), "attribute": list(attrs),
             "pmf": list(pmfs), "characteristic": sorted(chars), "agent type": list(types)}

    def unknown(kind: str, name: str, span: Span, where: str) -> Diagnostic:
        pool = known.get(kind, [])
        return diag("unknown-name", f"unknown {kind} '{name}' in {where}"
                    f"{did_you_mean(name, pool)}", span, fixes=replace_name(name, span, pool))

    for t in m.triggers:
        where = f"trigger '{t.event}'"
        if t.source not in goals:
            yield unknown("goal", t.source, t.source_span, where)
        if t.target not in goals:
            yield unknown("goal", t.target, t.target_span, where)
    for p in m.precedes:
        for name, span in ((p.before, p.span), (p.after, p.after_span)):
            if name not in goals:
                yield unknown("goal", name, span, "precedes")
    for pmf in m.pmfs:
        where = f"pmf '{pmf.name}'"
        if pmf.moderates not in attrs:
            yield unknown("attribute", pmf.moderates, pmf.span, where)
        for u in pmf.utilizes:
            if u not in pmfs:
                yield unknown("pmf", u, pmf.span, where)
    for r in m.roles:
        where = f"role '{r.name}'"
        for g in r.achieves:
            if g not in goals:
                yield unknown("goal", g, r.span_of("achieves", g), where)
        for c in r.requires:
            if c not in caps:
                yield unknown("capability", c, r.span_of("requires", c), where)
        for a in r.needs:
            if a not in attrs:
                yield unknown("attribute", a, r.span_of("needs", a), where)
        for u in r.uses:
            if u not in pmfs:
                yield unknown("pmf", u, r.span_of("uses", u), where)
        for ch, _ in r.contains:
            if ch not in chars:
                yield unknown("characteristic", ch, r.span, where)
        for gain in r.gains:
            if gain.name not in caps and gain.name not in attrs:
                yield unknown("capability or attribute", gain.name, gain.span, where)
    holders: list[tuple[str, tuple[tuple[str, float], ...], tuple[tuple[str, float], ...],
                        Span]] = []
    holders += [(f"agent type '{t.name}'", t.possesses, t.has, t.span) for t in m.agent_types]
    holders += [(f"agent '{a.name}'", a.possesses, a.has, a.span) for a in m.agents]
    for where, pos, has, span in holders:
        for c, _ in pos:
            if c not in caps:
                yield unknown("capability", c, span, where)
        for a, _ in has:
            if a not in attrs:
                yield unknown("attribute", a, span, where)
    for ag in m.agents:
        if ag.type is not None and ag.type not in types:
            yield unknown("agent type", ag.type, ag.type_span, f"agent '{ag.name}'")
