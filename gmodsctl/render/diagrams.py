"""DOT and Mermaid for goal models, role models and instance trees. Deterministic text
(golden-tested); SVG/PNG are produced by Graphviz's `dot` when it is installed."""

from __future__ import annotations

import shutil
import subprocess

from gmodsctl.model import Model
from gmodsctl.runtime.engine import Engine

STATE_COLOURS = {"triggered": "#fff2b3", "active": "#b9e6b3", "achieved": "#9ec5fe",
                 "failed": "#f5a3a3", "obviated": "#dddddd", "removed": "#eeeeee"}


def _q(s: str) -> str:
    return '"' + s.replace('"', '\\"') + '"'


def goal_label(m: Model, name: str) -> str:
    """The goal as the user wrote it (``@label``, e.g. an aT3 name with spaces), its
    identifier under it when they differ."""
    g = m.goal(name)
    label = dict(g.meta).get("label", name)
    lines = [label] if label == name else [label, f"[{name}]"]
    if g.params:
        lines.append("(" + ", ".join(p.name for p in g.params) + ")")
    if g.decomposition:
        lines.insert(0, f"«{g.decomposition}»")
    return "\\n".join(lines)


def model_dot(m: Model, roles: bool = False) -> str:
    out = [f"digraph {_q(m.name)} {{", "  rankdir=TB;",
           '  node [shape=box, style="rounded", fontname="Helvetica"];',
           '  edge [fontname="Helvetica", fontsize=10];']
    for g in m.goals:
        out.append(f"  {_q(g.name)} [label={_q(goal_label(m, g.name))}];")
    for g in m.goals:
        for c in g.children:
            out.append(f"  {_q(g.name)} -> {_q(c)} [arrowhead=none];")
    for t in m.triggers:
        keys = f"({', '.join(t.keys)})" if t.keys else ""
        style = 'style=dashed, color="#1f6f2f"' if t.positive else \
            'style=dashed, color="#b22222", arrowhead=tee'
        out.append(f"  {_q(t.source)} -> {_q(t.target)} [label={_q(t.event + keys)}, "
                   f"{style}, constraint=false];")
    for p in m.precedes:
        out.append(f"  {_q(p.before)} -> {_q(p.after)} [label=\"precedes\", style=dotted, "
                   "constraint=false];")
    if roles:
        out.append("  { rank=same; " + " ".join(_q(f"role:{r.name}") for r in m.roles) + " }")
        things = sorted({f"cap:{c}" for r in m.roles for c in r.requires} |
                        {f"attr:{a}" for r in m.roles for a in r.needs})
        if things:
            out.append("  { rank=max; " + " ".join(_q(t) for t in things) + " }")
        for r in m.roles:
            rid = f"role:{r.name}"
            out.append(f"  {_q(rid)} [label={_q(r.name)}, shape=ellipse, style=filled, "
                       'fillcolor="#eef3ff"];')
            for goal in r.achieves:
                out.append(f"  {_q(goal)} -> {_q(rid)} [label=\"achieves\", color=\"#4060a0\", "
                           "dir=back];")
            for c in r.requires:
                out.append(f"  {_q('cap:' + c)} [label={_q(c)}, shape=note];")
                out.append(f"  {_q(rid)} -> {_q('cap:' + c)} [label=\"requires\", "
                           "style=dashed];")
            for a in r.needs:
                out.append(f"  {_q('attr:' + a)} [label={_q(a)}, shape=component];")
                out.append(f"  {_q(rid)} -> {_q('attr:' + a)} [label=\"needs\", style=dashed];")
    out.append("}")
    return "\n".join(out) + "\n"


def _mid(s: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in s)


def model_mermaid(m: Model, roles: bool = False) -> str:
    out = ["flowchart TD"]
    for g in m.goals:
        label = goal_label(m, g.name).replace("\\n", "<br/>")
        out.append(f'  {_mid(g.name)}["{label}"]')
    for g in m.goals:
        for c in g.children:
            out.append(f"  {_mid(g.name)} --- {_mid(c)}")
    for t in m.triggers:
        keys = f"({', '.join(t.keys)})" if t.keys else ""
        arrow = "-.->" if t.positive else "-.-x"
        out.append(f'  {_mid(t.source)} {arrow}|"{t.event}{keys}"| {_mid(t.target)}')
    for p in m.precedes:
        out.append(f'  {_mid(p.before)} ==>|precedes| {_mid(p.after)}')
    if roles:
        for r in m.roles:
            out.append(f'  role_{_mid(r.name)}(["{r.name}"])')
            for goal in r.achieves:
                out.append(f"  role_{_mid(r.name)} -->|achieves| {_mid(goal)}")
            for c in r.requires:
                out.append(f'  cap_{_mid(c)}[/"{c}"/]')
                out.append(f"  role_{_mid(r.name)} -.->|requires| cap_{_mid(c)}")
            for a in r.needs:
                out.append(f'  attr_{_mid(a)}[("{a}")]')
                out.append(f"  role_{_mid(r.name)} -.->|needs| attr_{_mid(a)}")
    return "\n".join(out) + "\n"


def instances_dot(e: Engine, title: str = "instances") -> str:
    out = [f"digraph {_q(title)} {{", "  rankdir=TB;",
           '  node [shape=box, style="rounded,filled", fontname="Helvetica"];']
    for i in e.instances.values():
        vals = "\\n".join(f"{k}={v}" for k, v in i.values.items())
        who = ", ".join(f"{a.agent} ({a.role})" for a in e.assigned_to(i.id))
        label = f"{i.id}\\n[{i.state}]" + (f"\\n{vals}" if vals else "") + \
            (f"\\n→ {who}" if who else "")
        out.append(f"  {_q(i.id)} [label={_q(label)}, "
                   f"fillcolor={_q(STATE_COLOURS[i.state.value])}];")
    for i in e.instances.values():
        for c in i.children:
            out.append(f"  {_q(i.id)} -> {_q(c.id)} [arrowhead=none];")
    out.append("}")
    return "\n".join(out) + "\n"


def instances_mermaid(e: Engine) -> str:
    out = ["flowchart TD"]
    for i in e.instances.values():
        who = ", ".join(a.agent for a in e.assigned_to(i.id))
        out.append(f'  {_mid(i.id)}["{i.id}<br/>{i.state}' + (f"<br/>→ {who}" if who else "") +
                   '"]')
        out.append(f"  style {_mid(i.id)} fill:{STATE_COLOURS[i.state.value]}")
    for i in e.instances.values():
        for c in i.children:
            out.append(f"  {_mid(i.id)} --- {_mid(c.id)}")
    return "\n".join(out) + "\n"


class GraphvizMissing(Exception):
    pass


def dot_to(fmt: str, dot: str) -> bytes:
    exe = shutil.which("dot")
    if exe is None:
        raise GraphvizMissing("SVG and PNG need Graphviz's `dot`: install it (Debian/Ubuntu: "
                              "apt-get install graphviz; macOS: brew install graphviz), or use "
                              "--format dot or --format mermaid, which need nothing")
    done = subprocess.run([exe, f"-T{fmt}"], input=dot.encode("utf-8"), capture_output=True,
                          check=False, timeout=120)
    if done.returncode != 0:
        raise GraphvizMissing(f"dot failed: {done.stderr.decode('utf-8', 'replace')[:300]}")
    return done.stdout
