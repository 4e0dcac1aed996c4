"""Where goals, instances, events, keys, agents and roles are named in a trace (for the
language server's hover, completion and cross-file rename). Traces are one operation a
line (docs/traces.md), so a line's first words say what each later name is."""

from __future__ import annotations

import re

from gmodsctl import _regex
from gmodsctl.model.span import Span
from gmodsctl.parse.symbols import Occurrence
from gmodsctl.trace.parse import strip_comment

_INSTANCE = _regex.compile(r"\b([A-Za-z_]\w*)\[(\d+)\]")
_KV = _regex.compile(r"\b([A-Za-z_]\w*)\s*=(?!=)")


def _span(line: int, start: int, end: int) -> Span:
    return Span(line, start + 1, line, end + 1)


def line_symbols(n: int, raw: str) -> list[Occurrence]:
    """The occurrences on trace line ``n`` (1-based)."""
    code = strip_comment(raw)
    if not code:
        return []
    offset = len(raw) - len(raw.lstrip())
    text = raw[:offset + len(code)]
    out: list[Occurrence] = []
    taken: list[tuple[int, int]] = []

    def add(kind: str, name: str, start: int, end: int) -> None:
        out.append(Occurrence(kind, name, _span(n, start, end)))
        taken.append((start, end))

    for m in _INSTANCE.finditer(text):
        add("instance", m.group(0), m.start(), m.end())
        out.append(Occurrence("goal", m.group(1), _span(n, m.start(1), m.end(1))))
    words = list(re.finditer(r"[A-Za-z_]\w*", text))
    free = [w for w in words if not any(s <= w.start() < e for s, e in taken)]
    head = [w.group(0) for w in free[:3]]

    def word(i: int, kind: str) -> None:
        if i < len(free):
            add(kind, free[i].group(0), free[i].start(), free[i].end())

    op = head[0] if head else ""
    if op == "expect" and len(head) > 1 and head[1] == "refused":
        free, op = free[2:], head[2] if len(head) > 2 else ""
        head = [w.group(0) for w in free[:3]]
    if op == "event":
        word(1, "event")
    elif op == "create":
        word(1, "goal")
    elif op == "assign":
        word(1, "agent")
        if len(free) > 4 and free[3].group(0) == "as":
            word(4, "role")
    elif op == "unassign":
        word(1, "agent")
    elif op in ("add", "remove") and len(head) > 1 and head[1] == "agent":
        word(2, "agent")
        if op == "add" and len(free) > 3 and ":" in text[free[2].end():free[3].start()]:
            word(3, "agenttype")
    elif op == "set":
        word(1, "agent")
        if len(free) > 3:
            word(3, "attribute" if free[2].group(0) == "has" else "capability")
    elif op == "expect" and len(head) > 1:
        if head[1] == "count":
            word(2, "goal")
        elif head[1] == "property":
            word(2, "property")
        elif len(head) > 2 and head[2] in ("notified", "not"):
            word(1, "agent")
        elif "assigned to" in text:
            word(len(free) - 1, "agent")
    for m in re.finditer(r"\]\.([A-Za-z_]\w*)", text):
        out.append(Occurrence("key", m.group(1), _span(n, m.start(1), m.end(1))))
    if op in ("event", "modify", "create", "start") or "(" in text:
        for m in _KV.finditer(text):
            kind = "key"
            if op in ("add",) or op == "set":
                continue
            out.append(Occurrence(kind, m.group(1), _span(n, m.start(1), m.end(1))))
    if op == "add":
        clause = "capability"
        for m in re.finditer(r"\b(possesses|has)\b|\b([A-Za-z_]\w*)\s*=", text):
            if m.group(1):
                clause = "capability" if m.group(1) == "possesses" else "attribute"
            else:
                out.append(Occurrence(clause, m.group(2), _span(n, m.start(2), m.end(2))))
    out.sort(key=lambda o: (o.span, o.kind != "instance"))
    return out


def trace_symbols(text: str) -> list[Occurrence]:
    out: list[Occurrence] = []
    for n, raw in enumerate(text.split("\n"), start=1):
        out += line_symbols(n, raw)
    return out
