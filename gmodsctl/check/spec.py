"""Rules on the GMoDS specification model: C5.1, triggers, precedes, reachability."""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from gmodsctl.check.incremental import Each, Key, Part, Whole, run_parts
from gmodsctl.check.rules import diag, replace_name
from gmodsctl.model import Model
from gmodsctl.model.graphs import Digraph
from gmodsctl.model.span import Span, meta_get
from gmodsctl.model.spec import SpecGoal, Trigger
from gmodsctl.model.suggest import did_you_mean
from gmodsctl.model.types import compatible, describe
from gmodsctl.report.diagnostics import Diagnostic, Edit, Fix


def check_params(m: Model) -> Iterator[Diagnostic]:
    """Constraint 5.1 by soundness: every key of a spec goal has a source.

    ``C5.1`` (error): for some positive trigger t to g a key of g is neither a key of
    parent(g) nor of t; or g is untriggered and its parent lacks the key; or a negative
    trigger matches on a key its target lacks. ``C5.1-literal`` (off by default): the
    equality of Eq. 5.1 as printed - g lacks a key of its parent. ``trigger-key-ignored``
    (warning): t carries a key g does not have (the new instance ignores it).
    Triggered and untriggered goals are treated alike (docs/errata.md)."""
    yield from run_parts(PARAMS, m)


def _trigger_keys(m: Model, t: Trigger) -> Iterator[Diagnostic]:
    goals = m.goal_index
    if t.target not in goals:
        return
    target = goals[t.target]
    if not t.positive:
        for k in t.keys:
            if k not in target.keys:
                yield diag("C5.1", f"negative trigger '{t.event}' matches on key '{k}', "
                           f"which goal '{t.target}' does not have"
                           f"{did_you_mean(k, target.keys)}", t.span,
                           f"remove '{k}' from the trigger or add it to '{t.target}'")
        return
    parent_keys = set(goals[target.parent].keys) if target.parent in goals else set()
    for p in target.params:
        if p.name not in parent_keys and p.name not in t.keys:
            yield diag("C5.1", f"key '{p.name}' of goal '{t.target}' has no source when "
                       f"trigger '{t.event}' creates it: neither the trigger nor parent "
                       f"'{target.parent}' carries it", t.span,
                       f"add '{p.name}' to the keys of trigger '{t.event}'",
                       fixes=_add_key(t, p.name))
    for i, k in enumerate(t.keys):
        if k not in target.keys:
            at = t.key_spans[i] if i < len(t.key_spans) else t.span
            yield diag("trigger-key-ignored", f"trigger '{t.event}' carries key '{k}', "
                       f"which goal '{t.target}' does not have: the new instance ignores "
                       f"it{_suggest_key(t, k, target)}", at,
                       f"rename it to a key of '{t.target}', add it to the goal, or drop "
                       "it from the trigger", fixes=replace_name(k, at, target.keys))


def _target_and_parent(m: Model, t: Trigger) -> tuple[Key, ...]:
    target = m.goal_index.get(t.target)
    if target is None or target.parent is None:
        return (("goal", t.target),)
    return (("goal", t.target), ("goal", target.parent))


def _goal_keys(m: Model, g: SpecGoal) -> Iterator[Diagnostic]:
    goals = m.goal_index
    if g.parent is None or g.parent not in goals or goals.get(g.name) is not g:
        return
    parent = goals[g.parent]
    parent_keys = parent.keys        # (a few names: a tuple's `in` is a set's)
    if g.name not in m.triggers_to:  # (Model.is_triggered)
        for p in g.params:
            if p.name not in parent_keys:
                yield diag("C5.1", f"key '{p.name}' of goal '{g.name}' has no source: "
                           f"the goal has no positive trigger and parent '{g.parent}' "
                           f"lacks the key{did_you_mean(p.name, parent_keys)}",
                           p.span, f"add '{p.name}' to '{g.parent}' or trigger "
                           f"'{g.name}' with an event carrying '{p.name}'")
    carried = [set(t.keys) for t in m.triggers_to.get(g.name, ())]
    for p in g.params:
        q = parent.param(p.name)
        if carried and all(p.name in c for c in carried):
            continue          # every trigger gives it: nothing copies the parent's
        if q is not None and (q.type != "string" or q.domain is not None or
                              p.type != "string" or p.domain is not None) \
                and not compatible(q, p):
            yield diag("key-type", f"key '{p.name}' of goal '{g.name}' "
                       f"({describe(p)}) can take its value from parent '{g.parent}' "
                       f"({describe(q)}), but no value is both: every copy (Function "
                       "5.11, Eq. 5.7) would be refused", p.span,
                       f"give '{p.name}' compatible types in '{g.parent}' and "
                       f"'{g.name}'")
    have = g.keys
    for k in parent_keys:
        if k not in have:
            yield diag("C5.1-literal", f"key '{k}' of parent '{g.parent}' is missing from "
                       f"goal '{g.name}' (Eq. 5.1 as printed: params(g) = "
                       "params(parent(g)) ∪ params(t))", g.span,
                       f"add '{k}' to goal '{g.name}'")


def _self_parent_triggers(m: Model, g: SpecGoal) -> tuple[Key, ...]:
    if g.parent is None:
        return (("goal", g.name),)
    return (("goal", g.name), ("goal", g.parent), ("to", g.name))


def _triggers_into_and_below(m: Model, k: Key) -> Iterable[Trigger]:
    """The triggers to goal X and to X's children (X is their target's parent)."""
    kind, name = k
    if kind != "goal":
        return ()
    out = list(m.triggers_into.get(name, ()))
    for g in m.goals_named.get(name, ()):
        for c in g.children:
            out.extend(m.triggers_into.get(c, ()))
    return out


def _goals_and_children(m: Model, k: Key) -> Iterable[SpecGoal]:
    """Goals named X (one of them is goal_index's) and X's children (X is their parent);
    for a change in the triggers to X, the goals named X."""
    kind, name = k
    named = m.goals_named.get(name, ())
    if kind == "to":
        return named
    if kind != "goal":
        return ()
    out = list(named)
    for g in named:
        for c in g.children:
            out.extend(m.goals_named.get(c, ()))
    return out


PARAMS: tuple[Part, ...] = (
    Each("triggers", _trigger_keys, _target_and_parent,
         dependents=_triggers_into_and_below),
    Each("goals", _goal_keys, _self_parent_triggers, dependents=_goals_and_children),
)


def check_triggers(m: Model) -> Iterator[Diagnostic]:
    yield from run_parts(TRIGGERS, m)


def _trigger_signatures(m: Model) -> Iterator[Diagnostic]:
    seen: set[tuple[str, str, str, bool]] = set()
    signature: dict[tuple[str, str], tuple[str, ...]] = {}
    for t in m.triggers:
        key = (t.event, t.source, t.target, t.positive)
        if key in seen:
            yield diag("trigger-duplicate", f"trigger '{t.event}' {t.source} {t.arrow} "
                       f"{t.target} is declared twice", t.span)
        seen.add(key)
        sig = signature.setdefault((t.event, t.source), t.keys)
        if set(sig) != set(t.keys):
            yield diag("event-keys", f"event '{t.event}' from '{t.source}' is declared with "
                       f"keys ({', '.join(sig)}) and ({', '.join(t.keys)}): one occurrence "
                       f"carries all of them and each target takes its own", t.span)


def _trigger_scope(m: Model, t: Trigger) -> Iterator[Diagnostic]:
    goals = m.goal_index
    if t.source not in goals or t.target not in goals:
        return
    target = goals[t.target]
    if target.parent is None:
        yield diag("trigger-root", f"trigger '{t.event}' targets the root goal "
                   f"'{t.target}'", t.target_span)
        return
    if t.positive and target.parent != t.source and \
            target.parent not in set(m.ancestors(t.source)):
        yield diag("trigger-scope", f"the parent of '{t.target}' ('{target.parent}') is "
                   f"not '{t.source}' or an ancestor of it, so an instance created by "
                   f"'{t.event}' has no determined parent", t.span)


def _source_chain_and_target(m: Model, t: Trigger) -> tuple[Key, ...]:
    """The target, the source and the source's ancestors (their parents decide scope)."""
    goals = m.goal_index
    keys = [("goal", t.target), ("goal", t.source)]
    if t.source in goals and t.target in goals:
        keys.extend(("goal", a) for a in m.ancestors(t.source))
    return tuple(keys)


def _triggers_around(m: Model, k: Key) -> Iterable[Trigger]:
    """The triggers to or from goal X, and from X's descendants (X is an ancestor of
    their source)."""
    kind, name = k
    if kind != "goal":
        return ()
    out = [*m.triggers_into.get(name, ()), *m.triggers_from.get(name, ())]
    seen = {name}                # duplicate names can make the children a cycle
    stack = [c for g in m.goals_named.get(name, ()) for c in g.children]
    while stack:
        d = stack.pop()
        if d in seen:
            continue
        seen.add(d)
        out.extend(m.triggers_from.get(d, ()))
        stack.extend(c for g in m.goals_named.get(d, ()) for c in g.children)
    return out


TRIGGERS: tuple[Part, ...] = (
    Whole(("triggers",), _trigger_signatures),
    Each("triggers", _trigger_scope, _source_chain_and_target, dependents=_triggers_around),
)


def check_precedes(m: Model) -> Iterator[Diagnostic]:
    goals = m.goal_index
    graph = Digraph()
    for p in m.precedes:
        if p.before not in goals or p.after not in goals:
            continue
        if p.before == p.after or p.before in set(m.ancestors(p.after)) or \
                p.after in set(m.ancestors(p.before)):
            yield diag("precedes-ancestor", f"'{p.before}' precedes '{p.after}', but one is "
                       f"the other or its ancestor", p.span)
            continue
        graph.add_edge(p.before, p.after, p.span)
    reported: set[frozenset[str]] = set()
    for comp in graph.components():
        if len(comp) < 2 or frozenset(comp) in reported:
            continue
        reported.add(frozenset(comp))
        cycle = graph.cycle_in(comp)
        names = " -> ".join([cycle[0][0], *(v for _, v in cycle)])
        span = graph.succ[cycle[0][0]][cycle[0][1]]
        yield diag("precedes-cycle", f"precedes cycle: {names}", span)  # type: ignore[arg-type]


def check_reachability(m: Model) -> Iterator[Diagnostic]:
    """A goal exists if its parent exists and it is untriggered, or some positive
    trigger's source exists (least fixpoint)."""
    yield from run_parts(REACHABILITY, m)


def _reachability(m: Model) -> Iterator[Diagnostic]:
    goals = m.goal_index
    root = m.root
    if root is None:
        return
    exists = {root.name}
    changed = True
    while changed:
        changed = False
        for g in m.goals:
            if g.name in exists or g.parent not in exists:
                continue
            trig = m.triggers_to.get(g.name, ())
            if not trig or any(t.source in exists for t in trig):
                exists.add(g.name)
                changed = True
    for g in m.goals:
        if g.name not in exists and g.parent is not None and g.name in goals:
            parent_ok = g.parent in exists
            why = ("every trigger that creates it comes from a goal that can never exist"
                   if parent_ok else f"its parent '{g.parent}' can never exist")
            if parent_ok:
                yield diag("unreachable", f"goal '{g.name}' can never be instantiated: {why}",
                           g.span)


def _positive_edge(t: Trigger) -> tuple[str, str, bool]:
    return (t.source, t.target, t.positive)


def _place(g: SpecGoal) -> tuple[str, str | None, Span]:
    return (g.name, g.parent, g.span)


REACHABILITY: tuple[Part, ...] = (
    Whole(("goals", "triggers"), _reachability, {"goals": _place,
                                                  "triggers": _positive_edge}),
)


def _add_key(t: Trigger, key: str) -> tuple[Fix, ...]:
    """Quick fix for a key with no source: carry it on the trigger."""
    if t.key_spans:
        end = t.key_spans[-1]
        edit = Edit(Span(end.end_line, end.end_col, end.end_line, end.end_col), f", {key}")
    elif t.event_span.line:
        e = t.event_span
        edit = Edit(Span(e.end_line, e.end_col, e.end_line, e.end_col), f"({key})")
    else:
        return ()
    return (Fix(f"add '{key}' to the keys of trigger '{t.event}'", (edit,)),)


def _suggest_key(t: Trigger, key: str, target: SpecGoal) -> str:
    """"Did you mean" among the target's keys, preferring those of the same declared
    type: an aT3 class (``@type``) or a gmodsctl type (issue 25)."""
    want = meta_get(t.meta, f"type_{key}")
    if want:
        from gmodsctl.at3.reader import AT3_CLASS

        same = [p.name for p in target.params
                if (meta_get(p.meta, "type") or AT3_CLASS.get(p.type)) == want]
        hint = did_you_mean(key, same)
        if hint:
            return hint
    return did_you_mean(key, target.keys)
