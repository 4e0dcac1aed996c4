"""Writing a model as aT3 ``.goal`` and ``.role`` XML, the shapes the aT3 plugin and the
GMoDS 2.1 / OMACS runtimes read. What aT3 cannot hold (attributes, PMFs, goodness,
agents, tables, parameter domains) is listed in ``dropped`` (docs/compatibility.md)."""

from __future__ import annotations

from dataclasses import field
from xml.sax.saxutils import quoteattr

from gmodsctl import _regex
from gmodsctl._dataclass import dataclass
from gmodsctl.at3.layout import auto_layout
from gmodsctl.at3.reader import AT3_CLASS, default_id
from gmodsctl.model import Model, Trigger
from gmodsctl.model.span import Meta, meta_get


@dataclass
class Exported:
    goal_xml: str
    role_xml: str | None
    dropped: list[str] = field(default_factory=list)


_NOT_XML = _regex.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")
"""Characters XML 1.0 cannot hold, even escaped; export leaves them out."""


_REMOVED: list[str] = []
"""Values that lost characters XML cannot hold, in this export (reported, not silent)."""


def _clean(v: str) -> str:
    out = _NOT_XML.sub("", v)
    if out != v:
        _REMOVED.append(out[:40])
    return out


def _attrs(pairs: list[tuple[str, str]]) -> str:
    return "".join(f" {k}={quoteattr(_clean(v))}" for k, v in pairs)


def _shape(meta: Meta, default: str) -> list[tuple[str, str]]:
    parts = (meta_get(meta, "layout") or default).split(" ")
    parts += [""] * (4 - len(parts))
    return list(zip(("x", "y", "width", "height"), parts[:4], strict=True))


def _param_line(indent: str, name: str, meta: Meta, prefix: str = "",
                ptype: str = "string") -> str:
    def get(k: str) -> str:
        return meta_get(meta, f"{k}{prefix}") or ""

    attrs = _attrs([("name", get("label") or name), ("collection", get("collection")),
                    ("type", get("type") or AT3_CLASS.get(ptype, ""))])
    return f"{indent}<parameter{attrs}/>"


def _trigger_lines(m: Model, t: Trigger, ids: dict[str, str]) -> list[str]:
    tag = "triggers" if t.positive else "negative_triggers"
    meta = t.meta
    attrs = _attrs([("name", meta_get(meta, "label") or t.event),
                    ("min", meta_get(meta, "min") or ""), ("max", meta_get(meta, "max") or "")])
    out = [f"\t\t<{tag}{attrs}>", f"\t\t\t<child>{ids[t.target]}</child>"]
    bends = meta_get(meta, "bendpoints")
    for b in bends.split(";") if bends else []:
        x, _, y = b.partition(",")
        out.append(f"\t\t\t<bendpoint{_attrs([('x', x), ('y', y)])}/>")
    for k in t.keys:
        target = m.goal_index[t.target].param(k) if t.target in m.goal_index else None
        out.append(_param_line("\t\t\t", k, meta, f"_{k}",
                               target.type if target is not None else "string"))
    out.append(f"\t\t</{tag}>")
    return out


def goal_xml(m: Model) -> str:
    ids = {g.name: meta_get(g.meta, "id") or default_id("goal", g.name)
           for g in m.goals}
    layout = auto_layout(m)
    diagram = [("version", meta_get(m.meta, "version") or "1.1"),
               ("name", m.title if m.title is not None else m.name),
               ("embedded", meta_get(m.meta, "embedded") or "false")]
    out = ['<?xml version="1.0" encoding="UTF-8"?>', f"<GoalDiagram{_attrs(diagram)}>"]
    for g in m.goals:
        get = dict(g.meta).get
        attrs = [("id", ids[g.name]), ("name", get("label") or g.name),
                 ("number", get("number") or ""), ("preference", get("preference") or "1.0"),
                 *_shape(g.meta, layout.get(g.name, "10 10 -1 -1")),
                 ("definition", get("definition") or ""),
                 ("description", get("description") or ""), ("color", get("color") or "No")]
        out.append(f"\t<Goal{_attrs(attrs)}>")
        for p in g.params:
            out.append(_param_line("\t\t\t", p.name, p.meta, ptype=p.type))
        for c in g.children:
            out += [f"\t\t<{g.decomposition or 'and'}>", f"\t\t\t<child>{ids[c]}</child>",
                    f"\t\t</{g.decomposition or 'and'}>"]
        for t in m.triggers_from.get(g.name, ()):
            if t.target in ids:
                out += _trigger_lines(m, t, ids)
        for pr in m.precedes:
            if pr.before == g.name and pr.after in ids:
                out += ["\t\t<precedes>", f"\t\t\t<child>{ids[pr.after]}</child>",
                        "\t\t</precedes>"]
        out.append("\t</Goal>")
    out.append("</GoalDiagram>")
    return "\n".join(out) + "\n"


def role_xml(m: Model) -> str:
    goal_names = [g for g in dict.fromkeys(x for r in m.roles for x in r.achieves)
                  if g in m.goal_index]
    copy_ids = {g: default_id("role-goal", g) for g in goal_names}
    cap_ids = {c.name: meta_get(c.meta, "id") or default_id("capability", c.name)
               for c in m.capabilities}
    name = meta_get(m.meta, "roles") or f"{m.title or m.name} Role Model"
    head = _attrs([("version", "1.1"), ("name", name), ("embedded", "true")])
    out = ['<?xml version="1.0" encoding="UTF-8"?>', f"<RoleDiagram{head}>"]
    for c in m.capabilities:
        attrs = [("id", cap_ids[c.name]), ("name", meta_get(c.meta, "label") or c.name),
                 *_shape(c.meta, "10 10 -1 -1")]
        out += [f"\t<Capability{_attrs(attrs)}>", "\t</Capability>"]
    for g in goal_names:
        spec = m.goal_index[g]
        attrs = [("id", copy_ids[g]), ("name", meta_get(spec.meta, "label") or g),
                 ("number", meta_get(spec.meta, "number") or ""), ("preference", "1.0"),
                 ("x", "10"), ("y", "10"), ("width", "-1"), ("height", "-1"),
                 ("definition", ""), ("description", ""), ("color", "No")]
        out += [f"\t<Goal{_attrs(attrs)}>", "\t</Goal>"]
    for r in m.roles:
        attrs = [("id", meta_get(r.meta, "id") or default_id("role", r.name)),
                 ("name", meta_get(r.meta, "label") or r.name), *_shape(r.meta, "10 10 -1 -1")]
        out.append(f"\t<Role{_attrs(attrs)}>")
        for g in r.achieves:
            if g in copy_ids:
                score = meta_get(r.meta, f"score_{g}") or "1.0"
                ach = _attrs([("name", "achieves"), ("score", score)])
                out += [f"\t\t<achieves{ach}>", f"\t\t\t<child>{copy_ids[g]}</child>",
                        "\t\t</achieves>"]
        for cap in r.requires:
            if cap in cap_ids:
                out += ["\t\t<requires>", f"\t\t\t<child>{cap_ids[cap]}</child>",
                        "\t\t</requires>"]
        for k, v in r.meta:
            if k == "protocol":
                pairs = [tuple(x.split("=", 1)) for x in v.split(";") if "=" in x]
                out.append(f"\t\t<protocol{_attrs([(a, b) for a, b in pairs])}/>")
        out.append("\t</Role>")
    out += [f"\t{v}" for k, v in m.meta if k.startswith("actor_")]   # aT3 actors, as read
    out.append("</RoleDiagram>")
    return "\n".join(out) + "\n"


def export_model(m: Model) -> Exported:
    dropped = []
    for what, items in (("attributes", m.attributes), ("characteristics", m.characteristics),
                        ("tables", m.tables), ("pmfs", m.pmfs), ("agent types", m.agent_types),
                        ("agents", m.agents)):
        if items:
            dropped.append(f"{len(items)} {what}")
    if any(r.goodness is not None or r.needs or r.uses or r.contains or r.gains
           for r in m.roles):
        dropped.append("role goodness/needs/uses/contains/gains")
    if any(p.domain is not None for g in m.goals for p in g.params):
        dropped.append("parameter domains")
    _REMOVED.clear()
    goals = goal_xml(m)
    roles = role_xml(m) if m.roles or m.capabilities else None
    if _REMOVED:
        dropped.append(f"control characters XML 1.0 cannot hold, removed from "
                       f"{len(_REMOVED)} value(s) (first: {_REMOVED[0]!r})")
    return Exported(goals, roles, dropped)


def canonical(m: Model) -> Model:
    """The model as an aT3 file orders it: triggers and precedes grouped under their source
    goal (stably, so triggers of one event keep their order). Semantically the same model:
    only triggers of one source are ordered among themselves (Model.event_triggers)."""
    from dataclasses import replace

    index = {g.name: i for i, g in enumerate(m.goals)}
    return replace(m, triggers=tuple(sorted(m.triggers, key=lambda t: index.get(t.source, -1))),
                   precedes=tuple(sorted(m.precedes, key=lambda p: index.get(p.before, -1))))
