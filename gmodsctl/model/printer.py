"""The canonical ``.gmods`` text of a model. ``parse(print(m)) == m`` (property-tested)."""

from __future__ import annotations

import json
from collections.abc import Callable

from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.model.span import Meta
from gmodsctl.model.spec import Model, SpecGoal
from gmodsctl.model.types import type_text

_LEVEL = {"=>": 1, "or": 2, "and": 3, "==": 5, "!=": 5, "<": 5, "<=": 5, ">": 5, ">=": 5,
          "+": 6, "-": 6, "*": 7, "/": 7}


def fmt_number(v: float) -> str:
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def fmt_string(s: str) -> str:
    """A string literal; line and paragraph separators escaped too (json leaves them raw,
    and editors break lines there)."""
    return json.dumps(s, ensure_ascii=False).replace("\u2028", "\\u2028") \
        .replace("\u2029", "\\u2029").replace("\x85", "\\u0085")


def fmt_literal(v: str | float) -> str:
    return fmt_string(v) if isinstance(v, str) else fmt_signed(v)


def fmt_signed(v: float) -> str:
    return fmt_number(v) if v >= 0 else "-" + fmt_number(-v)


def expr_text(e: E.Expr, need: int = 0) -> str:
    """Minimal parentheses by precedence: if/let/forall/exists 0, => 1 (to the right),
    or 2, and 3, not 4, comparisons and ``is`` 5, + - 6, * / 7, unary minus 8, ``?`` 9,
    atoms 10."""
    text, level = _expr(e)
    return f"({text})" if level < need else text


def _expr(e: E.Expr) -> tuple[str, int]:
    match e:
        case E.Num(value=v):
            return fmt_number(v) if v >= 0 else f"({fmt_signed(v)})", 10
        case E.Str(value=s):
            return fmt_string(s), 10
        case E.Ref(path=p):
            return ".".join(p), 10
        case E.Index(table=t, key=k):
            return f"{t}[{expr_text(k)}]", 10
        case E.Call(fn=fn, args=args):
            return f"{fn}({', '.join(expr_text(a) for a in args)})", 10
        case E.Sum(var=v, collection=c, body=b):
            return f"sum({v} in {c}: {expr_text(b)})", 10
        case E.Count(collection=c):
            return f"count({c})", 10
        case E.CountOf(operand=o):
            text = expr_text(o)
            if isinstance(o, E.Ref) and len(o.path) == 1:
                text = f"({text})"  # count(NAME) is the other form
            return f"count({text})", 10
        case E.Default(expr=x, default=d):
            return f"{expr_text(x, 9)} ? {expr_text(d, 10)}", 9
        case E.Neg(operand=o):
            return f"-{expr_text(o, 8)}", 8
        case E.Not(operand=o):
            return f"not {expr_text(o, 4)}", 4
        case E.Is(subject=x, state=st):
            return f"{expr_text(x, 6)} is {st}", 5
        case E.Binary(op="=>", left=left, right=right):
            return f"{expr_text(left, 2)} => {expr_text(right, 1)}", 1
        case E.Binary(op=op, left=left, right=right):
            lv = _LEVEL[op]
            if lv == 5:
                return f"{expr_text(left, 6)} {op} {expr_text(right, 6)}", 5
            return f"{expr_text(left, lv)} {op} {expr_text(right, lv + 1)}", lv
        case E.If(cond=c, then=t, orelse=o):
            return f"if {expr_text(c)} then {expr_text(t)} else {expr_text(o)}", 0
        case E.Let(bindings=bs, body=b):
            binds = ", ".join(f"{n} = {expr_text(v)}" for n, v in bs)
            return f"let {binds} in {expr_text(b)}", 0
        case E.Quant(kind=k, vars=vs, domain=d, body=b):
            return f"{k} {', '.join(vs)} in {d}: {expr_text(b)}", 0
    raise TypeError(f"not an expression: {e!r}")


def _values(pairs: tuple[tuple[str, float], ...]) -> str:
    return ", ".join(f"{k} = {fmt_signed(v)}" for k, v in pairs)


def annotations_text(meta: Meta, sep: str = " ") -> str:
    """``@key("value")`` for each annotation, followed by ``sep`` (empty when none)."""
    if not meta:
        return ""
    return " ".join(f"@{k}({fmt_string(v)})" for k, v in meta) + sep


Origin = Callable[[object], str | None]
"""A comment to print above a declaration (``gmodsctl import`` says where it came from)."""


def _no_origin(_: object) -> str | None:
    return None


def comment_text(text: str) -> str:
    """Text that stays inside a ``//`` comment: every character that could end it or hide
    something (a line break, CR, U+2028, other controls and invisibles) is written as a
    ``\\uXXXX`` escape (issue 28: an aT3 name with a newline injected a property)."""
    return "".join(c if c.isprintable() else f"\\u{ord(c):04x}" for c in text)


def _note(indent: str, note: str | None) -> list[str]:
    return [f"{indent}// {comment_text(note)}"] if note else []


def _goal_lines(m: Model, g: SpecGoal, indent: str, out: list[str],
                origin: Origin = _no_origin) -> None:
    params = ""
    if g.params:
        parts = []
        for p in g.params:
            head = annotations_text(p.meta) + p.name + type_text(p)
            if p.domain is None:
                parts.append(head)
            else:
                parts.append(f"{head} in {{{', '.join(fmt_string(v) for v in p.domain)}}}")
        params = f"({', '.join(parts)})"
    out.extend(_note(indent, origin(g)))
    if g.meta:
        out.append(indent + annotations_text(g.meta, ""))
    head = f"{indent}goal {g.name}{params}"
    if g.decomposition:
        head += f" {g.decomposition}"
    kids = [m.goal_index[c] for c in g.children]
    if kids:
        out.append(head + " {")
        for k in kids:
            _goal_lines(m, k, indent + "    ", out, origin)
        out.append(indent + "}")
    else:
        out.append(head)


def model_text(m: Model, origin: Origin = _no_origin) -> str:
    out = [f"{annotations_text(m.meta, chr(10))}model {m.name}"]
    if m.title is not None:
        out.append(f"title {fmt_string(m.title)}")
    for c in m.capabilities:
        out.extend(_note("", origin(c)))
        out.append(f"{annotations_text(c.meta)}capability {c.name}")
    for attr in m.attributes:
        out.append(f"attribute {attr.name} : {attr.kind} {attr.better}")
    for ch in m.characteristics:
        out.append(f"characteristic {ch.name}")
    for tb in m.tables:
        entries = ", ".join(f"{fmt_literal(k)}: {fmt_literal(v)}" for k, v in tb.entries)
        out.append(f"table {tb.name} = {{ {entries} }}")
    for root in (g for g in m.goals if g.parent is None):
        _goal_lines(m, root, "", out, origin)
    for tr in m.triggers:
        keys = f"({', '.join(tr.keys)})" if tr.keys else ""
        out.append(f"{annotations_text(tr.meta)}trigger {tr.event}{keys} : {tr.source} "
                   f"{tr.arrow} {tr.target}")
    for p in m.precedes:
        out.append(f"{p.before} precedes {p.after}")
    for f in m.pmfs:
        uses = f" utilizes {', '.join(f.utilizes)}" if f.utilizes else ""
        out.append(f"pmf {f.name} moderates {f.moderates}{uses} = {expr_text(f.body)}")
    for r in m.roles:
        out.extend(_note("", origin(r)))
        out.append(f"{annotations_text(r.meta, chr(10))}role {r.name} {{")
        for kw, names in (("achieves", r.achieves), ("requires", r.requires),
                          ("needs", r.needs), ("uses", r.uses)):
            if names:
                out.append(f"    {kw} {', '.join(names)}")
        if r.contains:
            out.append(f"    contains {_values(r.contains)}")
        for gain in r.gains:
            when = f" when {expr_text(gain.when)}" if gain.when is not None else ""
            out.append(f"    gains {gain.name} = {fmt_signed(gain.value)}{when}")
        if r.goodness is not None:
            out.append(f"    goodness = {expr_text(r.goodness)}")
        out.append("}")
    for at in m.agent_types:
        out.append(f"agenttype {at.name} {{{_agent_body(at.possesses, at.has)} }}")
    for ag in m.agents:
        typ = f" : {ag.type}" if ag.type else ""
        body = _agent_body(ag.possesses, ag.has)
        out.append(f"agent {ag.name}{typ}" + (f" {{{body} }}" if body else ""))
    for pr in m.properties:
        kw = "lemma" if pr.lemma else "property"
        assuming = f" assuming {', '.join(pr.assuming)}" if pr.assuming else ""
        out.append(f"{annotations_text(pr.meta)}{kw} {pr.name} : {property_text(pr)}"
                   f"{assuming}")
    return "\n".join(out) + "\n"


def property_text(p: Property) -> str:
    """What follows ``property NAME :``."""
    fair = f" under {p.fairness} fairness" if p.fairness else ""
    if p.kind == "eventually":
        assert p.body is not None
        return f"eventually {expr_text(p.body)}{fair}"
    if p.kind == "leadsto":
        body = p.body
        prefix = ""
        if isinstance(body, E.Quant):
            prefix = f"{body.kind} {', '.join(body.vars)} in {body.domain}: "
            body = body.body
        assert isinstance(body, E.Binary) and body.op == "leads to"
        return f"{prefix}{expr_text(body.left)} leads to {expr_text(body.right)}{fair}"
    if p.kind != "robust":
        assert p.body is not None
        return f"{p.kind} {expr_text(p.body)}"
    if p.lose_capability is not None:
        return f"robust against loss of capability {p.lose_capability}"
    n = p.lose_agents
    return f"robust against loss of {n} agent{'' if n == 1 else 's'}"


def _agent_body(pos: tuple[tuple[str, float], ...], has: tuple[tuple[str, float], ...]) -> str:
    body = ""
    if pos:
        body += f" possesses {_values(pos)}"
    if has:
        body += f" has {_values(has)}"
    return body
