"""The parsed model for people (an indented tree) and for programs (JSON)."""

from __future__ import annotations

import json
from typing import Any

from gmodsctl.model import Model
from gmodsctl.model.printer import expr_text, fmt_number
from gmodsctl.model.types import type_text


def _goal_label(m: Model, name: str) -> str:
    g = m.goal_index[name]
    params = ""
    if g.params:
        params = "(" + ", ".join(p.name + type_text(p) + (" in {" + ", ".join(p.domain) + "}"
                                                          if p.domain else "")
                                 for p in g.params) + ")"
    tags: list[str] = [g.decomposition] if g.decomposition else []
    if m.is_triggered(name):
        tags.append("triggered by " + ", ".join(sorted({t.event for t in m.triggers_to[name]})))
    return f"{name}{params}" + (f"  [{'; '.join(tags)}]" if tags else "")


def model_tree(m: Model) -> str:
    out = [f"model {m.name}" + (f" - {m.title}" if m.title else "")]
    roots = [g.name for g in m.goals if g.parent is None]
    if roots:
        out.append("goals")
    for root in roots:
        stack: list[tuple[str, str, bool]] = [(root, "", True)]
        while stack:
            name, prefix, last = stack.pop()
            out.append(f"{prefix}{'`-- ' if last else '|-- '}{_goal_label(m, name)}")
            kids = m.goal_index[name].children
            child_prefix = prefix + ("    " if last else "|   ")
            for i in reversed(range(len(kids))):
                stack.append((kids[i], child_prefix, i == len(kids) - 1))
    if m.triggers:
        out.append("triggers")
        for tr in m.triggers:
            keys = f"({', '.join(tr.keys)})" if tr.keys else ""
            out.append(f"    {tr.event}{keys}: {tr.source} {tr.arrow} {tr.target}")
    if m.precedes:
        out.append("precedes")
        out.extend(f"    {p.before} precedes {p.after}" for p in m.precedes)
    if m.capabilities:
        out.append("capabilities  " + ", ".join(c.name for c in m.capabilities))
    for attr in m.attributes:
        out.append(f"attribute     {attr.name}: {attr.kind}, {attr.better} is better")
    if m.characteristics:
        out.append("characteristics  " + ", ".join(c.name for c in m.characteristics))
    for tb in m.tables:
        out.append(f"table {tb.name}: " + ", ".join(f"{k!r}: {v!r}" for k, v in tb.entries))
    for p in m.pmfs:
        uses = f" utilizes {', '.join(p.utilizes)}" if p.utilizes else ""
        out.append(f"pmf {p.name} moderates {p.moderates}{uses}")
        out.append(f"    = {expr_text(p.body)}")
    for r in m.roles:
        out.append(f"role {r.name}")
        for kw, items in (("achieves", r.achieves), ("requires", r.requires),
                          ("needs", r.needs), ("uses", r.uses)):
            if items:
                out.append(f"    {kw:9} {', '.join(items)}")
        if r.contains:
            out.append("    contains  " + ", ".join(f"{k} = {fmt_number(v)}"
                                                    for k, v in r.contains))
        for g in r.gains:
            out.append(f"    gains     {g.name} = {fmt_number(g.value)}" +
                       (f" when {expr_text(g.when)}" if g.when is not None else ""))
        out.append("    goodness  " + (expr_text(r.goodness) if r.goodness is not None
                                       else "rcf (Eq. 3.1)"))
    for ag in m.agents:
        pos = ", ".join(f"{k}={fmt_number(v)}" for k, v in m.agent_possesses(ag).items())
        has = ", ".join(f"{k}={fmt_number(v)}" for k, v in m.agent_has(ag).items())
        line = f"agent {ag.name}" + (f" : {ag.type}" if ag.type else "")
        if pos:
            line += f"  possesses {pos}"
        if has:
            line += f"  has {has}"
        out.append(line)
    return "\n".join(out)


def model_dict(m: Model) -> dict[str, Any]:
    return {
        "model": m.name,
        "title": m.title,
        "meta": dict(m.meta),
        "goals": [{"name": g.name, "params": [{"name": p.name, "domain": list(p.domain)
                                               if p.domain is not None else None,
                                               "type": p.type,
                                               "range": list(p.range) if p.range else None,
                                               "meta": dict(p.meta)}
                                              for p in g.params],
                   "decomposition": g.decomposition, "parent": g.parent,
                   "children": list(g.children), "line": g.span.line, "meta": dict(g.meta)}
                  for g in m.goals],
        "triggers": [{"event": t.event, "keys": list(t.keys), "source": t.source,
                      "target": t.target, "positive": t.positive, "line": t.span.line,
                      "meta": dict(t.meta)}
                     for t in m.triggers],
        "precedes": [{"before": p.before, "after": p.after} for p in m.precedes],
        "capabilities": [c.name for c in m.capabilities],
        "attributes": [{"name": a.name, "kind": a.kind, "better": a.better}
                       for a in m.attributes],
        "characteristics": [c.name for c in m.characteristics],
        "tables": [{"name": t.name, "entries": [[k, v] for k, v in t.entries]}
                   for t in m.tables],
        "pmfs": [{"name": p.name, "moderates": p.moderates, "utilizes": list(p.utilizes),
                  "body": expr_text(p.body)} for p in m.pmfs],
        "roles": [{"name": r.name, "achieves": list(r.achieves), "requires": list(r.requires),
                   "needs": list(r.needs), "uses": list(r.uses),
                   "contains": dict(r.contains),
                   "gains": [{"name": g.name, "value": g.value,
                              "when": expr_text(g.when) if g.when is not None else None}
                             for g in r.gains],
                   "goodness": expr_text(r.goodness) if r.goodness is not None else None}
                  for r in m.roles],
        "agent_types": [{"name": t.name, "possesses": dict(t.possesses), "has": dict(t.has)}
                        for t in m.agent_types],
        "agents": [{"name": a.name, "type": a.type, "possesses": m.agent_possesses(a),
                    "has": m.agent_has(a)} for a in m.agents],
    }


def model_json(m: Model) -> str:
    return json.dumps(model_dict(m), indent=2, ensure_ascii=False)
