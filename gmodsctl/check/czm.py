"""CzM constraints on uses/moderates/utilizes (4.6, 4.7, 4.9, 4.10) and organization
coverage warnings."""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from gmodsctl.check.incremental import Each, Key, Part, Whole, run_parts
from gmodsctl.check.rules import diag
from gmodsctl.model import Model, Role, SpecGoal
from gmodsctl.model.graphs import Digraph
from gmodsctl.report.diagnostics import Diagnostic


def check_czm(m: Model) -> Iterator[Diagnostic]:
    yield from run_parts(CZM, m)


def _pmf_cycles(m: Model) -> Iterator[Diagnostic]:
    pmfs = m.pmf_index
    graph = Digraph()
    for p in m.pmfs:
        graph.add_node(p.name)
        for u in p.utilizes:
            if u in pmfs:
                graph.add_edge(p.name, u)
    for comp in graph.components():
        if len(comp) > 1 or any(graph.has_edge(n, n) for n in comp):
            first = min(comp, key=lambda n: pmfs[n].span)
            yield diag("C4.9", f"pmfs {', '.join(sorted(comp))} utilize each other in a cycle",
                       pmfs[first].span)


def _role_pmfs(m: Model, r: Role) -> Iterator[Diagnostic]:
    pmfs = m.pmf_index
    needs = set(r.needs)
    moderated: dict[str, str] = {}
    for u in r.uses:
        if u not in pmfs:
            continue
        f = pmfs[u]
        if f.moderates not in needs:
            yield diag("C4.6", f"role '{r.name}' uses pmf '{u}', which moderates "
                       f"'{f.moderates}', but does not need '{f.moderates}'", r.span)
        if f.moderates in moderated:
            yield diag("C4.7", f"role '{r.name}' uses pmfs '{moderated[f.moderates]}' and "
                       f"'{u}', which both moderate '{f.moderates}'", r.span)
        moderated.setdefault(f.moderates, u)
        for dep in m.pmf_closure(u):
            a = pmfs[dep].moderates
            if a not in needs and dep != u:
                yield diag("C4.10", f"role '{r.name}' uses pmf '{u}', which utilizes "
                           f"'{dep}' (moderating '{a}'), but does not need '{a}'", r.span)
    for g in r.achieves:
        if g in m.goal_index and not m.is_leaf(g):
            yield diag("achieves-nonleaf", f"role '{r.name}' achieves '{g}', which has "
                       "subgoals; only leaf goals are assigned", r.span)


def _achieved_and_pmfs(m: Model, r: Role) -> Iterator[Key]:
    yield from (("goal", g) for g in r.achieves)
    if r.uses:
        yield ("pool", "pmfs")


CZM: tuple[Part, ...] = (
    Whole(("pmfs",), _pmf_cycles),
    Each("roles", _role_pmfs, _achieved_and_pmfs, ("pmfs",)),
)


def can_play(r: Role, pos: dict[str, float], has: dict[str, float]) -> bool:
    """The 0-cases of Eq. 4.13: every required capability scores > 0, every needed
    attribute is present."""
    return all(pos.get(c, 0.0) > 0 for c in r.requires) and all(x in has for x in r.needs)


def obtainable(m: Model, pos: dict[str, float], has: dict[str, float]
               ) -> tuple[dict[str, float], dict[str, float]]:
    """What an agent has, plus what it can gain by playing roles it can play (Table 2.2
    *Gains*), to a fixpoint."""
    pos, has = dict(pos), dict(has)
    gainers = [r for r in m.roles if r.gains]    # (only they change anything: 909 roles
    changed = bool(gainers)                      # without gains were each tried for
    while changed:                               # every agent, 14 ms at 10,000 goals)
        changed = False
        for r in gainers:
            if not can_play(r, pos, has):
                continue
            for g in r.gains:
                target = pos if g.name in m.capability_names else has
                if target.get(g.name, 0.0) < g.value or g.name not in target:
                    target[g.name] = g.value
                    changed = True
    return pos, has


def check_coverage(m: Model) -> Iterator[Diagnostic]:
    yield from run_parts(COVERAGE, m)


def _no_role(m: Model, g: SpecGoal) -> Iterator[Diagnostic]:
    if m.roles and not g.children and g.name not in m.achieved:
        yield diag("no-role", f"no role achieves leaf goal '{g.name}'", g.span)


def _achievers(m: Model, g: SpecGoal) -> tuple[Key, ...]:
    return (("achieved", g.name), ("pool", "has-roles"))


def _playable(m: Model, r: Role) -> Iterator[Diagnostic]:
    agents = _obtainable(m)
    if agents and not any(can_play(r, pos, has) for pos, has in agents):
        yield diag("unplayable-role", f"no agent can play role '{r.name}': none "
                   "possesses every required capability and has every needed "
                   "attribute", r.span)


_OBTAINABLE: list[tuple[Model, tuple[object, ...],
                        list[tuple[dict[str, float], dict[str, float]]]]] = []
"""The last model's agents with what they can obtain, with the model and the very
objects it was computed from (agents, agent types, capabilities, what each role
requires, needs and gains): the fixpoint is redone only when one of them changed."""


def _obtainable(m: Model) -> list[tuple[dict[str, float], dict[str, float]]]:
    if _OBTAINABLE and _OBTAINABLE[0][0] is m:
        return _OBTAINABLE[0][2]
    key = (m.agents, m.agent_types, m.capabilities,
           tuple((r.requires, r.needs, r.gains) for r in m.roles))
    if _OBTAINABLE and _same_key(_OBTAINABLE[0][1], key):
        got = _OBTAINABLE[0][2]
    else:
        got = [obtainable(m, m.agent_possesses(a), m.agent_has(a)) for a in m.agents]
    _OBTAINABLE[:] = [(m, key, got)]
    return got


def _same_key(a: tuple[object, ...], b: tuple[object, ...]) -> bool:
    return all(x is y or x == y for x, y in zip(a, b, strict=True))


def _players(m: Model, r: Role) -> tuple[Key, ...]:
    return (("pool", "agents"), ("pool", "agent-types"), ("pool", "capabilities"),
            ("pool", "playing"))


def _holder_ranges(m: Model) -> Iterator[Diagnostic]:
    attrs = m.attribute_index
    holders = [(f"agent type '{t.name}'", t.possesses, t.has, t.span) for t in m.agent_types]
    holders += [(f"agent '{a.name}'", a.possesses, a.has, a.span) for a in m.agents]
    for where, pos, has, span in holders:
        for c, v in pos:
            if not 0.0 <= v <= 1.0:
                yield diag("range", f"{where} possesses {c} = {v:g}, outside [0, 1]", span)
        for x, v in has:
            attr = attrs.get(x)
            if attr is not None and not attr.in_range(v):
                rng = "[0, 1]" if attr.kind == "quality" else "[0, inf)"
                yield diag("range", f"{where} has {x} = {v:g}, outside {rng} for a "
                           f"{attr.kind} attribute", span)


def _goals_achieved(m: Model, k: Key) -> Iterable[SpecGoal]:
    kind, name = k
    if kind == "achieved":
        return m.goals_named.get(name, ())
    return m.goals if k == ("pool", "has-roles") else ()


COVERAGE: tuple[Part, ...] = (
    Each("goals", _no_role, _achievers, ("has-roles",), dependents=_goals_achieved),
    Each("roles", _playable, _players, ("agents", "agent-types", "capabilities",
                                        "playing")),
    Whole(("attributes", "agent_types", "agents"), _holder_ranges),
)
