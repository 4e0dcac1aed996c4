"""Reading aT3 ``<GoalDiagram>`` and ``<RoleDiagram>`` files into a :class:`Model`.

Every element the language can hold is kept: structure as structure, the rest (labels,
numbers, preferences, descriptions, parameter types, layout, identifiers) as annotations
in a fixed order. Every problem is a diagnostic with file, line and column; nothing is
returned then (docs/compatibility.md)."""

from __future__ import annotations

import gc
import uuid
from collections.abc import Sequence
from dataclasses import field, replace
from pathlib import Path

from gmodsctl._dataclass import dataclass
from gmodsctl.at3.layout import auto_layout
from gmodsctl.at3.names import identifier
from gmodsctl.at3.xmltree import Element, XmlError, parse_xml
from gmodsctl.model import Model, Param, Precedes, SpecGoal, Trigger
from gmodsctl.model.org import Named, Role
from gmodsctl.model.span import Meta, Span
from gmodsctl.model.suggest import did_you_mean
from gmodsctl.model.types import ParamType
from gmodsctl.report.diagnostics import Diagnostic, Severity

NAMESPACE = uuid.UUID("6f1d7c2e-5b1a-4c55-9d33-0a1b2c3d4e5f")

CODES = {
    "at3-xml": "the file is not well-formed XML, or declares a DOCTYPE or entities",
    "at3-element": "an element or attribute the aT3 format does not have where it stands",
    "at3-ref": "a <child> names no goal (or capability) of the model",
    "at3-root": "the goal model has no root goal, or more than one",
    "at3-structure": "a goal with two parents, a decomposition cycle, or <and> with <or>",
    "at3-name": "two elements whose names become the same identifier",
}
"""Diagnostic codes of the importer (docs/compatibility.md)."""


class At3Failure(Exception):
    """The files cannot be imported; ``diagnostics`` say where and why."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        super().__init__("; ".join(d.message for d in diagnostics))
        self.diagnostics = diagnostics


def default_id(kind: str, name: str) -> str:
    """The identifier export writes for an element without ``@id`` (stable)."""
    return str(uuid.uuid5(NAMESPACE, f"{kind}/{name}"))


def _meta(pairs: list[tuple[str, str | None]]) -> Meta:
    return tuple((k, v) for k, v in pairs if v is not None)


def _differs(value: str | None, default: str) -> str | None:
    return value if value is not None and value != default else None


@dataclass
class _Reader:
    path: str
    problems: list[Diagnostic] = field(default_factory=list)

    def error(self, code: str, message: str, span: Span, hint: str | None = None) -> None:
        self.problems.append(Diagnostic(code, Severity.ERROR, message, span,
                                        hint or CODES[code], self.path))

    def tree(self, data: bytes, tag: str) -> Element | None:
        try:
            root = parse_xml(data)
        except XmlError as err:
            self.error("at3-xml", err.message, err.span)
            return None
        if root.tag != tag:
            self.error("at3-element", f"the root element is <{root.tag}>, expected <{tag}>",
                       root.span, "give gmodsctl import an agentTool III .goal file first, "
                       "then .role files")
            return None
        return root

    def attr(self, el: Element, name: str) -> str | None:
        value = el.attrs.get(name)
        if value is None:
            self.error("at3-element", f"<{el.tag}> has no '{name}' attribute", el.span)
        return value

    def unknown(self, el: Element, inside: str, allowed: tuple[str, ...]) -> None:
        self.error("at3-element", f"unknown element <{el.tag}> in <{inside}> (expected "
                   f"{', '.join(f'<{a}>' for a in allowed)}){did_you_mean(el.tag, allowed)}",
                   el.span)

    def refs(self, el: Element) -> list[tuple[str, Element]]:
        return [(c.text.strip(), c) for c in el.children if c.tag == "child"]


@dataclass
class _GoalXml:
    el: Element
    id: str
    text: str
    name: str
    params: tuple[Param, ...] = ()
    decomposition: str | None = None
    children: list[tuple[str, Element]] = field(default_factory=list)
    triggers: list[tuple[Element, bool]] = field(default_factory=list)
    precedes: list[tuple[str, Element]] = field(default_factory=list)


GOAL_ITEMS = ("parameter", "and", "or", "triggers", "negative_triggers", "precedes")
TRIGGER_ITEMS = ("child", "parameter", "bendpoint")


def _param(r: _Reader, el: Element, implied: str | None = None) -> Param | None:
    """A ``<parameter>``; its class is kept as ``@type`` unless it is the one export
    writes anyway (``implied``: for a goal's key, what its mapped type implies)."""
    text = r.attr(el, "name")
    if text is None:
        return None
    name = identifier(text)
    cls = el.attrs.get("type") or None
    ptype = at3_type(cls, el.attrs.get("collection"))
    if implied is None:
        implied = AT3_CLASS.get(ptype)
    meta = _meta([("label", text if text != name else None),
                  ("type", cls if cls != implied else None),
                  ("collection", el.attrs.get("collection") or None)])
    return Param(name, None, el.span, meta, ptype)


AT3_CLASS = {"number": "Double", "int": "Integer", "bool": "Boolean"}
"""The aT3 class export writes for a typed key with no ``@type`` of its own (issue 26)."""

_AT3_TYPES: dict[str, ParamType] = {
    **dict.fromkeys(("int", "integer", "long", "short", "byte", "biginteger"), "int"),
    **dict.fromkeys(("double", "float", "number", "real", "bigdecimal"), "number"),
    **dict.fromkeys(("boolean", "bool"), "bool")}


def _implied(g: _GoalXml, key: str) -> str | None:
    """The class export writes for ``key`` of a trigger into ``g`` (its typed key's)."""
    p = next((p for p in g.params if p.name == key), None)
    return AT3_CLASS.get(p.type) if p is not None else None


def at3_type(cls: str | None, collection: str | None) -> ParamType:
    """The gmodsctl type of an aT3 parameter's class (issue 26): Java's number and truth
    classes (``int``, ``Integer``, ``java.lang.Double``, ``boolean``, and aT3's ``Int``)
    map to ``int``/``number``/``bool``; any other class, or a collection, stays a string
    (the class is kept as ``@type`` either way, so export writes it back)."""
    if not cls or collection:
        return "string"
    base = cls.strip().rsplit(".", 1)[-1].lower()
    return _AT3_TYPES.get(base, "string")


def _goal(r: _Reader, el: Element) -> _GoalXml | None:
    gid, text = r.attr(el, "id"), r.attr(el, "name")
    if gid is None or text is None:
        return None
    g = _GoalXml(el, gid, text, identifier(text))
    params: list[Param] = []
    kinds: set[str] = set()
    for c in el.children:
        if c.tag == "parameter":
            p = _param(r, c)
            if p is not None:
                params.append(p)
        elif c.tag in ("and", "or"):
            kinds.add(c.tag)
            g.children.extend(r.refs(c))
            for x in c.children:
                if x.tag != "child":
                    r.unknown(x, c.tag, ("child",))
        elif c.tag in ("triggers", "negative_triggers"):
            g.triggers.append((c, c.tag == "triggers"))
        elif c.tag == "precedes":
            g.precedes.extend(r.refs(c))
            for x in c.children:
                if x.tag != "child":
                    r.unknown(x, c.tag, ("child",))
        else:
            r.unknown(c, "Goal", GOAL_ITEMS)
    if len(kinds) > 1:
        r.error("at3-structure", f"goal '{text}' decomposes with both <and> and <or>", el.span,
                "a goal is either an AND or an OR goal: choose one")
    g.decomposition = kinds.pop() if len(kinds) == 1 else None
    g.params = tuple(params)
    return g


def _trigger(r: _Reader, el: Element, positive: bool, source: str,
             goals: dict[str, _GoalXml]) -> list[Trigger]:
    text = r.attr(el, "name")
    if text is None:
        return []
    event = identifier(text)
    keys: list[str] = []
    key_spans: list[Span] = []
    key_meta: list[tuple[str, str | None]] = []
    bends: list[str] = []
    targets: list[tuple[str, Element]] = []
    for c in el.children:
        if c.tag == "child":
            targets.append((c.text.strip(), c))
        elif c.tag == "parameter":
            p = _param(r, c, "")      # a trigger's key: what its targets imply, below
            if p is not None:
                keys.append(p.name)
                key_spans.append(p.span)
                key_meta.extend((f"{k}_{p.name}", v) for k, v in p.meta)
        elif c.tag == "bendpoint":
            bends.append(f"{c.attrs.get('x', '')},{c.attrs.get('y', '')}")
        else:
            r.unknown(c, el.tag, TRIGGER_ITEMS)
    if not targets:
        r.error("at3-ref", f"trigger '{text}' has no <child> target", el.span)
    key_meta = [(k, v) for k, v in key_meta if not (
        k.startswith("type_") and v and targets and all(
            (t := goals.get(tid)) is not None and v == _implied(t, k[5:])
            for tid, _ in targets))]
    meta = _meta([("label", text if text != event else None),
                  ("min", el.attrs.get("min") or None), ("max", el.attrs.get("max") or None),
                  ("bendpoints", ";".join(bends) or None), *key_meta])
    out: list[Trigger] = []
    for tid, c in targets:
        target = goals.get(tid)
        if target is None:
            r.error("at3-ref", f"trigger '{text}' of goal '{goals[source].text}' points at "
                    f"'{tid}', which is no goal of this model", c.span)
            continue
        out.append(Trigger(event, tuple(keys), goals[source].name, target.name, positive,
                           el.span, goals[source].el.span, c.span, meta,
                           key_spans=tuple(key_spans)))
    return out


def _tree(r: _Reader, goals: dict[str, _GoalXml]) -> list[str]:
    """Goal ids in pre-order from the one root; problems reported on the way."""
    parent: dict[str, str] = {}
    for g in goals.values():
        for cid, c in g.children:
            if cid not in goals:
                r.error("at3-ref", f"goal '{g.text}' has a child '{cid}', which is no goal of "
                        "this model", c.span)
            elif cid in parent and parent[cid] != g.id:
                r.error("at3-structure", f"goal '{goals[cid].text}' is a child of both "
                        f"'{goals[parent[cid]].text}' and '{g.text}'", c.span,
                        "a goal has one parent: copy the goal under another name")
            else:
                parent[cid] = g.id
    roots = [g for g in goals.values() if g.id not in parent]
    if len(roots) != 1:
        where = roots[1].el.span if len(roots) > 1 else next(iter(goals.values())).el.span
        names = ", ".join(f"'{g.text}' (line {g.el.line})" for g in roots)
        r.error("at3-root", "the goal model has " + (f"{len(roots)} root goals: {names}"
                if roots else "no root goal (every goal is some goal's child)"), where,
                "put every goal under one root goal")
        return []
    order: list[str] = []
    seen: set[str] = set()
    stack = [roots[0].id]
    while stack:
        gid = stack.pop()
        if gid in seen:
            continue
        seen.add(gid)
        order.append(gid)
        kids = [cid for cid, _ in goals[gid].children if cid in goals]
        stack.extend(reversed(list(dict.fromkeys(kids))))
    for g in goals.values():
        if g.id not in seen:
            r.error("at3-structure", f"goal '{g.text}' is not below the root: its parents "
                    "form a cycle", g.el.span)
            break
    return order


def _unique(r: _Reader, kind: str, items: list[tuple[str, str, Span]]) -> None:
    """(identifier, original text, span): two different texts with one identifier."""
    first: dict[str, tuple[str, Span]] = {}
    for name, text, span in items:
        if name in first:
            other, where = first[name]
            r.error("at3-name", f"{kind} '{text}' and {kind} '{other}' (line {where.line}) "
                    f"both become the identifier '{name}'", span,
                    f"rename one of the {kind}s in agentTool III")
        else:
            first[name] = (text, span)


def _same_text(r: _Reader, kind: str, items: list[tuple[str, str, Span]]) -> None:
    """(identifier, original text, span) of names that are shared by text - parameter
    keys (a key is matched by name across goals and triggers) and events (triggers of
    one name are one event): one identifier must come from one text (issue 28)."""
    first: dict[str, tuple[str, Span]] = {}
    for name, text, span in items:
        got = first.setdefault(name, (text, span))
        if got[0] != text:
            r.error("at3-name", f"{kind} '{text}' and {kind} '{got[0]}' (line {got[1].line}) "
                    f"both become the identifier '{name}'", span,
                    f"rename one of the {kind}s in agentTool III")


def read_goal_model(data: bytes, path: str) -> Model:
    r = _Reader(path)
    root = r.tree(data, "GoalDiagram")
    if root is None:
        raise At3Failure(r.problems)
    diagram = root.attrs.get("name", "")
    stem = Path(path).name.rsplit(".", 1)[0] if path else ""
    model_name = identifier(stem or diagram or "imported")
    goals: dict[str, _GoalXml] = {}
    for el in root.children:
        if el.tag != "Goal":
            r.unknown(el, "GoalDiagram", ("Goal",))
            continue
        g = _goal(r, el)
        if g is None:
            continue
        if g.id in goals:
            r.error("at3-name", f"two goals have the id '{g.id}'", el.span)
            continue
        goals[g.id] = g
    if not goals and not r.problems:
        r.error("at3-root", "the goal model holds no <Goal>", root.span)
    _unique(r, "goal", [(g.name, g.text, g.el.span) for g in goals.values()])
    order = _tree(r, goals) if goals else []
    if r.problems:
        raise At3Failure(r.problems)
    parent_of = {cid: g.id for g in goals.values() for cid, _ in g.children}
    specs = [SpecGoal(goals[gid].name, goals[gid].params, goals[gid].decomposition,  # type: ignore[arg-type]
                      goals[parent_of[gid]].name if gid in parent_of else None,
                      tuple(dict.fromkeys(goals[c].name for c, _ in goals[gid].children)),
                      goals[gid].el.span) for gid in order]
    triggers: list[Trigger] = []
    precedes: list[Precedes] = []
    for gid in order:
        g = goals[gid]
        for el, positive in g.triggers:
            triggers.extend(_trigger(r, el, positive, gid, goals))
        for pid, c in g.precedes:
            if pid not in goals:
                r.error("at3-ref", f"goal '{g.text}' precedes '{pid}', which is no goal of "
                        "this model", c.span)
            else:
                precedes.append(Precedes(g.name, goals[pid].name, c.span, c.span))
    _same_text(r, "event", [(t.event, dict(t.meta).get("label", t.event), t.span)
                            for t in triggers])
    _same_text(r, "parameter", [(p.name, dict(p.meta).get("label", p.name), p.span)
                                for g in goals.values() for p in g.params] +
               [(k, dict(t.meta).get(f"label_{k}", k), t.span)
                for t in triggers for k in t.keys])
    if r.problems:
        raise At3Failure(r.problems)
    title = diagram if diagram and diagram != model_name else None
    model = Model(model_name, title, tuple(specs), tuple(triggers), tuple(precedes),
                  span=root.span,
                  meta=_meta([("version", _differs(root.attrs.get("version"), "1.1")),
                              ("embedded", _differs(root.attrs.get("embedded"), "false"))]))
    layout = auto_layout(model)
    final = []
    for gid, spec in zip(order, specs, strict=True):
        a = goals[gid].el.attrs
        shape = " ".join(a.get(k, "") for k in ("x", "y", "width", "height"))
        meta = _meta([
            ("id", _differs(a.get("id"), default_id("goal", spec.name))),
            ("label", _differs(goals[gid].text, spec.name)),
            ("number", a.get("number") or None),
            ("preference", _differs(a.get("preference"), "1.0")),
            ("definition", a.get("definition") or None),
            ("description", a.get("description") or None),
            ("layout", _differs(shape, layout.get(spec.name, ""))),
            ("color", _differs(a.get("color"), "No"))])
        final.append(replace(spec, meta=meta))
    return replace(model, goals=tuple(final))


ROLE_DIAGRAM_ITEMS = ("Actor", "Capability", "Goal", "Role")
ROLE_ITEMS = ("achieves", "requires", "protocol")


def _shape(el: Element) -> str:
    return " ".join(el.attrs.get(k, "") for k in ("x", "y", "width", "height"))


def xml_text(el: Element) -> str:
    """An element as compact XML (attributes in file order): how an ``<Actor>``, which has
    no meaning for gmodsctl, is kept as an annotation and written back by export."""
    from xml.sax.saxutils import escape, quoteattr

    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in el.attrs.items())
    inner = escape(el.text.strip()) + "".join(xml_text(c) for c in el.children)
    return f"<{el.tag}{attrs}>{inner}</{el.tag}>" if inner else f"<{el.tag}{attrs}/>"


def read_role_model(data: bytes, path: str, goals: Model
                    ) -> tuple[list[Named], list[Role], str, list[tuple[str, str]]]:
    """Capabilities and roles of one ``<RoleDiagram>``; its goals are matched to the goal
    model by name (their identifiers differ between the two files). ``<Actor>`` elements
    (aT3's use-case actors; no meaning for goal models or CzM) come back as annotations
    ``@actor_N("<Actor .../>")`` that export writes back (issue 25)."""
    r = _Reader(path)
    root = r.tree(data, "RoleDiagram")
    if root is None:
        raise At3Failure(r.problems)
    by_text = {meta_label(g): g.name for g in goals.goals}
    caps: dict[str, Named] = {}
    goal_ids: dict[str, str] = {}
    unknown: dict[str, tuple[str, Element]] = {}
    roles: list[Role] = []
    role_els: list[Element] = []
    actors: list[tuple[str, str]] = []
    for el in root.children:
        if el.tag == "Actor":
            actors.append((f"actor_{len(actors) + 1}", xml_text(el)))
        elif el.tag == "Capability":
            cid, text = r.attr(el, "id"), r.attr(el, "name")
            if cid is None or text is None:
                continue
            name = identifier(text)
            caps[cid] = Named(name, el.span, _meta([
                ("id", _differs(cid, default_id("capability", name))),
                ("label", _differs(text, name)),
                ("layout", _differs(_shape(el), "10 10 -1 -1"))]))
        elif el.tag == "Goal":
            gid, text = r.attr(el, "id"), r.attr(el, "name")
            if gid is None or text is None:
                continue
            found = by_text.get(text) or (identifier(text) if identifier(text) in
                                          goals.goal_index else None)
            if found is None:  # an error only if a role achieves it (below)
                unknown[gid] = (text, el)
                continue
            goal_ids[gid] = found
        elif el.tag == "Role":
            role_els.append(el)
        else:
            r.unknown(el, "RoleDiagram", ROLE_DIAGRAM_ITEMS)
    for gid, (text, el) in unknown.items():
        if any(ref == gid for ro in role_els for c in ro.children if c.tag == "achieves"
               for ref, _ in r.refs(c)):
            r.error("at3-ref", f"a role achieves the role model's goal '{text}', which is no "
                    f"goal of the goal model{did_you_mean(text, by_text)}", el.span,
                    "role models name goals of the goal model, matched by name")
    for el in role_els:
        role = _role(r, el, goals.name, caps, goal_ids, set(unknown))
        if role is not None:
            roles.append(role)
    _unique(r, "capability", [(c.name, meta_label_named(c), c.span) for c in caps.values()])
    _unique(r, "role", [(ro.name, meta_label_named(ro), ro.span) for ro in roles])
    if r.problems:
        raise At3Failure(r.problems)
    return list(caps.values()), roles, root.attrs.get("name", ""), actors


def _role(r: _Reader, el: Element, model: str, caps: dict[str, Named],
          goal_ids: dict[str, str], reported: set[str]) -> Role | None:
    rid, text = r.attr(el, "id"), r.attr(el, "name")
    if rid is None or text is None:
        return None
    name = identifier(text)
    achieves: list[str] = []
    requires: list[str] = []
    scores: list[tuple[str, str | None]] = []
    protocols: list[tuple[str, str | None]] = []
    for c in el.children:
        if c.tag == "achieves":
            for gid, ch in r.refs(c):
                goal = goal_ids.get(gid)
                if goal is None and gid in reported:
                    continue
                if goal is None:
                    r.error("at3-ref", f"role '{text}' achieves '{gid}', which is no goal of "
                            "the role model", ch.span)
                    continue
                achieves.append(goal)
                scores.append((f"score_{goal}", _differs(c.attrs.get("score"), "1.0")))
        elif c.tag == "requires":
            for cid, ch in r.refs(c):
                cap = caps.get(cid)
                if cap is None:
                    r.error("at3-ref", f"role '{text}' requires '{cid}', which is no "
                            "capability of the role model", ch.span)
                    continue
                requires.append(cap.name)
        elif c.tag == "protocol":
            protocols.append(("protocol", ";".join(f"{k}={v}" for k, v in
                                                   sorted(c.attrs.items()))))
        else:
            r.unknown(c, "Role", ROLE_ITEMS)
    meta = _meta([("id", _differs(rid, default_id("role", name))),
                  ("label", _differs(text, name)),
                  ("layout", _differs(_shape(el), "10 10 -1 -1")), *scores, *protocols])
    return Role(name, tuple(dict.fromkeys(achieves)), tuple(dict.fromkeys(requires)),
                span=el.span, meta=meta)


def meta_label(g: SpecGoal) -> str:
    return dict(g.meta).get("label", g.name)


def meta_label_named(x: Named | Role) -> str:
    return dict(x.meta).get("label", x.name)


def read_at3(goal: tuple[bytes, str], roles: Sequence[tuple[bytes, str]] = ()) -> Model:
    """A ``.goal`` file and any ``.role`` files -> one model; :class:`At3Failure` lists
    every problem (with file, line and column) and nothing is returned then."""
    was_enabled = gc.isenabled()
    gc.disable()  # the reader allocates only acyclic objects (as the .gmods parser does)
    try:
        return _read_at3(goal, roles)
    finally:
        if was_enabled:
            gc.enable()


def _read_at3(goal: tuple[bytes, str], roles: Sequence[tuple[bytes, str]]) -> Model:
    model = read_goal_model(*goal)
    caps: dict[str, Named] = {}
    all_roles: list[Role] = []
    diagrams: list[tuple[str, str]] = []
    problems: list[Diagnostic] = []
    for data, path in roles:
        try:
            c, rs, diagram, actors = read_role_model(data, path, model)
        except At3Failure as err:
            problems.extend(err.diagnostics)
            continue
        for cap in c:
            caps.setdefault(cap.name, cap)
        seen = {ro.name for ro in all_roles}
        for ro in rs:
            if ro.name in seen:
                problems.append(Diagnostic("at3-name", Severity.ERROR, f"role '{ro.name}' is "
                                           "declared by two role models", ro.span,
                                           CODES["at3-name"], path))
            all_roles.append(ro)
        if diagram != f"{model.title or model.name} Role Model":
            diagrams.append(("roles", diagram))
        n = sum(k.startswith("actor_") for k, _ in diagrams)
        diagrams += [(f"actor_{n + i + 1}", text) for i, (_, text) in enumerate(actors)]
    if problems:
        raise At3Failure(problems)
    return replace(model, capabilities=tuple(caps.values()), roles=tuple(all_roles),
                   meta=model.meta + tuple(diagrams))


def sibling_roles(goal_path: Path) -> list[Path]:
    """The role model that goes with a goal model by aT3's naming, if it exists:
    ``X.role`` or ``...RoleModel.role`` beside ``...GoalModel.goal``."""
    stem = goal_path.name.rsplit(".", 1)[0]
    names = [f"{stem}.role"]
    if "Goal" in stem:
        head, _, tail = stem.rpartition("Goal")
        names.append(f"{head}Role{tail}.role")
    for n in names:
        q = goal_path.with_name(n)
        if q.is_file():
            return [q]
    return []


def load_at3(goal_path: Path, role_paths: list[Path] | None = None) -> Model:
    """Read a ``.goal`` file and its ``.role`` files (``None``: the sibling by aT3's
    naming). Raises OSError when a file cannot be read, :class:`At3Failure` when it
    cannot be imported."""
    roles = sibling_roles(goal_path) if role_paths is None else role_paths
    return read_at3((goal_path.read_bytes(), str(goal_path)),
                    [(q.read_bytes(), str(q)) for q in roles])
