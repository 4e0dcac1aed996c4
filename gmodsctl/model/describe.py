"""What a spec goal is, as data: its keys and where each comes from (Constraint 5.1's
sources), its triggers, ``precedes``, roles and the properties that mention it. The
language server's hover renders these as Markdown and ``gmodsctl view`` as a panel, so
the two say the same thing (issue 27)."""

from __future__ import annotations

from gmodsctl._dataclass import dataclass
from gmodsctl.model.expr import Count, Is, Quant, Ref, walk
from gmodsctl.model.printer import fmt_literal
from gmodsctl.model.spec import Model
from gmodsctl.model.types import type_text


@dataclass(frozen=True)
class KeyFacts:
    name: str
    domain: tuple[str, ...]
    """The literals of ``in {...}`` as written (empty: any string)."""
    sources: str
    """Markdown: ``parent `P``` and/or ``trigger `e```, the start values, or no source."""
    type: str = ""
    """`` : number in [0, 100]`` as declared (issue 26); empty for a string key."""


@dataclass(frozen=True)
class GoalFacts:
    name: str
    label: str
    kind: str
    """``leaf goal``, ``and goal`` or ``or goal``."""
    parent: str | None
    keys: tuple[KeyFacts, ...]
    triggers_in: tuple[tuple[str, str, str], ...]
    """(event, arrow, source goal) of every trigger into the goal, negative ones included."""
    triggers_out: tuple[tuple[str, tuple[str, ...], str, str], ...]
    """(event, keys, arrow, target goal)."""
    preceded_by: tuple[str, ...]
    precedes: tuple[str, ...]
    achieved_by: tuple[str, ...]
    """Roles that achieve it (leaves only; empty for a non-leaf)."""
    leaf: bool
    properties: tuple[str, ...]
    """Properties whose body names the goal (quantifier domain, ``count``, ``is``)."""


def key_sources(m: Model, goal: str, key: str) -> str:
    """Where an instance of ``goal`` gets ``key`` (Constraint 5.1's sources)."""
    g = m.goal_index[goal]
    parent = m.goal_index.get(g.parent) if g.parent else None
    from_parent = parent is not None and key in parent.keys
    by = [t.event for t in m.triggers_to.get(goal, ()) if key in t.keys]
    parts = ([f"parent `{g.parent}`"] if from_parent else []) + [f"trigger `{e}`" for e in by]
    if not parts:
        return "**no source** (C5.1)" if m.is_triggered(goal) or parent else "the start values"
    return " and ".join(parts) + (" (both)" if from_parent and by else "")


def goals_named_by(m: Model, body: object) -> set[str]:
    """Spec goals a property body names."""
    out: set[str] = set()
    for node in walk(body):  # type: ignore[arg-type]
        match node:
            case Quant(domain=str(d)) | Count(collection=str(d)):
                out.add(d)
            case Is(subject=Ref(path=(name,))):
                out.add(name)
    return out & set(m.goal_index)


def _goal_properties(m: Model) -> dict[str, tuple[str, ...]]:
    """The properties that name each goal, in declaration order (once per model: the
    page describes every goal)."""
    got = m.__dict__.get("_goal_properties")
    if got is None:
        out: dict[str, list[str]] = {}
        for p in m.properties:
            if p.body is not None:
                for g in sorted(goals_named_by(m, p.body)):
                    out.setdefault(g, []).append(p.name)
        got = m.__dict__["_goal_properties"] = {k: tuple(v) for k, v in out.items()}
    return got


def goal_facts(m: Model, name: str) -> GoalFacts:
    """What hover and the page say of a goal: look-ups in the model's indexes, so that
    describing every goal of a large model is linear."""
    g = m.goal_index[name]
    ins = m.triggers_to.get(name, ()) + tuple(t for t in m.triggers_into.get(name, ())
                                              if not t.positive)
    before, after = m.precedes_by_goal
    return GoalFacts(
        name=name, label=dict(g.meta).get("label", name),
        kind="leaf goal" if not g.children else f"{g.decomposition or 'and'} goal",
        parent=g.parent,
        keys=tuple(KeyFacts(p.name, tuple(fmt_literal(v) for v in p.domain or ()),
                            key_sources(m, name, p.name), type_text(p)) for p in g.params),
        triggers_in=tuple((t.event, t.arrow, t.source) for t in ins),
        triggers_out=tuple((t.event, tuple(t.keys), t.arrow, t.target)
                           for t in m.triggers_from.get(name, ())),
        preceded_by=before.get(name, ()),
        precedes=after.get(name, ()),
        achieved_by=tuple(r.name for r in m.roles_achieving(name)) if not g.children else (),
        leaf=not g.children,
        properties=_goal_properties(m).get(name, ()))


def goal_markdown(f: GoalFacts) -> str:
    """The hover text (Markdown)."""
    lines = [f"**{f.kind} `{f.name}`**" + (f" — child of `{f.parent}`" if f.parent else
                                            " — the root")]
    if f.keys:
        lines.append("\nkeys:")
        for k in f.keys:
            dom = f" in {{{', '.join(k.domain)}}}" if k.domain else ""
            lines.append(f"- `{k.name}{k.type}`{dom} — from {k.sources}")
    if f.triggers_in:
        lines.append("\ntriggers in: " + ", ".join(
            f"`{e}` {arrow} from `{s}`" for e, arrow, s in f.triggers_in))
    if f.triggers_out:
        lines.append("\ntriggers out: " + ", ".join(
            f"`{e}`({', '.join(keys)}) {arrow} `{t}`" for e, keys, arrow, t in f.triggers_out))
    if f.preceded_by:
        lines.append("\npreceded by: " + ", ".join(f"`{b}`" for b in f.preceded_by))
    if f.precedes:
        lines.append("\nprecedes: " + ", ".join(f"`{a}`" for a in f.precedes))
    if f.leaf:
        lines.append("\nachieved by: " + (", ".join(f"`{r}`" for r in f.achieved_by) or
                                          "no role (`achievable`)"))
    if f.properties:
        lines.append("\nproperties: " + ", ".join(f"`{p}`" for p in f.properties))
    return "\n".join(lines)
