"""Parsing ``.trace`` files (grammar/trace.lark) into :class:`~gmodsctl.trace.ops.Trace`."""

from __future__ import annotations

import re
from dataclasses import replace
from functools import cache
from typing import Any

from lark import Lark, Token, Transformer, Tree
from lark.exceptions import UnexpectedInput

from gmodsctl.parse.errors import ParseFailure, failure_from_lark
from gmodsctl.parse.gmods import unquote
from gmodsctl.parse.grammars import grammar_text, lark_parser
from gmodsctl.trace import ops as T


def strip_comment(line: str) -> str:
    """The line without a trailing ``//`` comment (not inside a string)."""
    if "//" not in line:
        return line.strip()
    quoted = False
    i = 0
    while i < len(line):
        ch = line[i]
        if ch == "\\" and quoted:
            i += 2
            continue
        if ch == '"':
            quoted = not quoted
        elif not quoted and line.startswith("//", i):
            return line[:i].strip()
        i += 1
    return line.strip()


def _value(tok: Token) -> str:
    return unquote(tok) if tok.type == "STRING" else str(tok)


class _Build(Transformer[Token, Any]):
    def start(self, c: list[Any]) -> list[Any]:
        return c

    def kv(self, c: list[Token]) -> tuple[str, str]:
        return (str(c[0]), _value(c[1]))

    def nkv(self, c: list[Token]) -> tuple[str, float]:
        return (str(c[0]), float(c[1]))

    def kvs(self, c: list[Any]) -> list[Any]:
        return c

    def args(self, c: list[Any]) -> list[Any]:
        return c[0] or []

    def model_stmt(self, c: list[Token]) -> T.Op:
        return T.ModelRef(unquote(c[0]), line=c[0].line or 0)

    def semantics_stmt(self, c: list[Token]) -> T.Op:
        return T.SemanticsOp(str(c[0]), line=c[0].line or 0)

    def agent_clause(self, c: list[Any]) -> tuple[str, list[tuple[str, float]]]:
        return (str(c[0]), c[1:])

    def agent_values(self, c: list[Any]) -> list[Any]:
        return c

    def __default__(self, data: Any, children: list[Any], meta: Any) -> Any:
        """Every operation's rule: the operation class builds itself (``T.BY_RULE``)."""
        cls = T.BY_RULE.get(str(data))
        if cls is None:
            return Tree(data, children, meta)
        return cls.build(str(data), children)

    def expect(self, c: list[Any]) -> T.Op:
        op: T.Op = c[0]
        return op

    def expect_refused(self, c: list[Any]) -> T.Op:
        return T.ExpectRefused(c[0])

    def expect_value(self, c: list[Token]) -> T.Op:
        return T.Expect("value", str(c[0]), str(c[1]), str(c[2]), _value(c[3]),
                        line=c[0].line or 0)

    def expect_state(self, c: list[Token]) -> T.Op:
        return T.Expect("state", str(c[0]), value=str(c[1]), line=c[0].line or 0)

    def expect_notified(self, c: list[Token]) -> T.Op:
        return T.Expect("notified", str(c[0]), value=str(c[1]), line=c[0].line or 0)

    def expect_not_notified(self, c: list[Token]) -> T.Op:
        return T.Expect("not-notified", str(c[0]), value=str(c[1]), line=c[0].line or 0)

    def expect_count(self, c: list[Token]) -> T.Op:
        return T.Expect("count", str(c[0]), cmp=str(c[1]), value=str(c[2]),
                        line=c[0].line or 0)

    def expect_assigned(self, c: list[Token]) -> T.Op:
        return T.Expect("assigned", str(c[0]), value=str(c[1]), line=c[0].line or 0)

    def expect_unassigned(self, c: list[Token]) -> T.Op:
        return T.Expect("unassigned", str(c[0]), line=c[0].line or 0)

    def expect_constraints(self, c: list[Token]) -> T.Op:
        return T.Expect("constraints")

    def expect_property(self, c: list[Token]) -> T.Op:
        return T.Expect("property", str(c[0]), line=c[0].line or 0)


@cache
def _parser() -> Lark:
    text = grammar_text("trace.lark")
    return lark_parser("trace.lark", text, parser="lalr", maybe_placeholders=True,
                       propagate_positions=True)


_ODD_SPACE = re.compile(r"[^\S \t\n]")
_KEYWORDS = frozenset(re.findall(r'"([a-z]+)"', grammar_text("trace.lark")))
_ID = r"[A-Za-z_][A-Za-z0-9_]*"
_INST = rf"{_ID}\[[0-9]+\]"
_VAL = r'"(?:[^"\\\n]|\\.)*"|-?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?|' + _ID
_KV = re.compile(rf"[ \t\f]*({_ID})[ \t\f]*=[ \t\f]*({_VAL})[ \t\f]*(?:,|$)")
_FAST = {
    "event": re.compile(rf"event[ \t\f]+({_ID})[ \t\f]*(?:\((.*)\))?[ \t\f]*by[ \t\f]+"
                        rf"({_INST})"),
    "modify": re.compile(rf"modify[ \t\f]+({_INST})[ \t\f]+(.+)"),
    "achieve": re.compile(rf"achieve[ \t\f]+({_INST})"),
    "fail": re.compile(rf"fail[ \t\f]+({_INST})"),
    "start": re.compile(r"start(?:[ \t\f]+(.*))?"),
    "model": re.compile(r'model[ \t\f]*("(?:[^"\\\n]|\\.)*")'),
    "semantics": re.compile(r"semantics[ \t\f]+([A-Za-z_][A-Za-z0-9_-]*)"),
}


def _fast_kvs(text: str | None) -> tuple[tuple[str, str], ...] | None:
    """``k=v, ...`` as the grammar reads it, or None (let the grammar decide)."""
    if text is None or not text.strip():
        return ()
    out: list[tuple[str, str]] = []
    pos = 0
    while pos < len(text):
        m = _KV.match(text, pos)
        if m is None or m.end() == pos:
            return None
        key, raw = m.group(1), m.group(2)
        if key in _KEYWORDS or (raw[0] not in '"-0123456789' and raw in _KEYWORDS):
            return None
        out.append((key, unquote(raw) if raw[0] == '"' else raw))
        pos = m.end()
        if text[pos - 1] == "," and not text[pos:].strip():
            return None  # a trailing comma is a syntax error
    return tuple(out)


def _fast_line(line: str, n: int) -> T.Op | None:
    """The hot operations of long traces, read without building a parse tree; None for
    anything else (the grammar reads it, and reports errors). Bound to the grammar by
    a differential test (tests/trace/test_fast_parse.py)."""
    head = line.split(None, 1)[0] if line else ""
    rx = _FAST.get(head)
    m = rx.fullmatch(line) if rx is not None else None
    if m is None:
        return None
    if head == "event":
        if m.group(1) in _KEYWORDS:
            return None
        kv = _fast_kvs(m.group(2)) if m.group(2) is not None else ()
        if kv is None or (m.group(2) is not None and not kv and m.group(2).strip()):
            return None
        return T.Event(m.group(1), kv, m.group(3), line=n, text=line)
    if head == "modify":
        kv = _fast_kvs(m.group(2))
        return T.Modify(m.group(1), kv, line=n, text=line) if kv else None
    if head == "model":
        return T.ModelRef(unquote(m.group(1)), line=n, text=line)
    if head == "semantics":
        return T.SemanticsOp(m.group(1), line=n, text=line)
    if head == "start":
        kv = _fast_kvs(m.group(1))
        return T.Start(kv, line=n, text=line) if kv is not None else None
    cls = T.Achieve if head == "achieve" else T.Fail
    return cls(m.group(1), line=n, text=line)


def parse_trace(text: str, path: str = "<trace>") -> T.Trace:
    """Parse a trace; raise :class:`ParseFailure` (with a span) on bad input. Lines of
    the common operations are read directly; a trace with any other line goes through
    the grammar whole (same result, property-tested)."""
    fast: list[T.Op] = []
    text_n = text.replace("\r\n", "\n")
    if _ODD_SPACE.search(text_n):
        return _parse_with_grammar(text, path)  # the grammar's whitespace rules
    for n, raw in enumerate(text_n.split("\n"), start=1):
        line = strip_comment(raw)
        if not line:
            continue
        op = _fast_line(line, n)
        if op is None:
            return _parse_with_grammar(text, path)
        fast.append(op)
    return T.Trace(path, tuple(fast))


def _parse_with_grammar(text: str, path: str) -> T.Trace:
    parser = _parser()
    try:
        tree = parser.parse(text + "\n")
    except UnexpectedInput as err:
        raise failure_from_lark(parser, err, text) from None
    lines = text.splitlines()
    out: list[T.Op] = []
    for stmt in tree.children:
        if not isinstance(stmt, Tree):
            continue
        meta_line = stmt.meta.line if not stmt.meta.empty else 0
        op = _Build().transform(stmt)
        src = lines[meta_line - 1] if 0 < meta_line <= len(lines) else ""
        out.append(replace(op, line=meta_line, text=strip_comment(src)))
    return T.Trace(path, tuple(out))


__all__ = ["ParseFailure", "parse_trace"]
