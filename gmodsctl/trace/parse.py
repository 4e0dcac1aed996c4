"""Parsing ``.trace`` files (grammar/trace.lark) into :class:`~gmodsctl.trace.ops.Trace`."""

from __future__ import annotations

import gc
import re
import sys
from collections.abc import Iterator
from dataclasses import replace
from functools import cache
from typing import Any

from lark import Lark, Token, Transformer, Tree
from lark.exceptions import UnexpectedInput, VisitError

from gmodsctl.model.span import Span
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
    "semantics": re.compile(r"semantics[ \t\f]+([A-Za-z_][A-Za-z0-9_.-]*)"),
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
        if raw[0] == '"' and "\\" in raw:
            return None   # escapes: the grammar reads them (and locates a bad one)
        out.append((_intern(key), unquote(raw) if raw[0] == '"' else raw))
        pos = m.end()
        if text[pos - 1] == "," and not text[pos:].strip():
            return None  # a trailing comma is a syntax error
    return tuple(out)


_intern = sys.intern
"""Names, keys and instance references repeat across a long trace: one string each."""


def _fast_line(line: str, n: int) -> T.Op | None:
    """The hot operations of long traces, read without building a parse tree; None for
    anything else (the grammar reads it, and reports errors). Bound to the grammar by
    a differential test (tests/trace/test_fast_parse.py). Steps come without their text;
    the reader adds it where it is not the canonical rendering."""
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
        return T.Event(_intern(m.group(1)), kv, _intern(m.group(3)), line=n)
    if head == "modify":
        kv = _fast_kvs(m.group(2))
        return T.Modify(_intern(m.group(1)), kv, line=n) if kv else None
    if head == "model":
        if "\\" in m.group(1):
            return None
        return T.ModelRef(unquote(m.group(1)), line=n, text=line)
    if head == "semantics":
        return T.SemanticsOp(m.group(1), line=n, text=line)
    if head == "start":
        kv = _fast_kvs(m.group(1))
        return T.Start(kv, line=n) if kv is not None else None
    cls = T.Achieve if head == "achieve" else T.Fail
    return cls(_intern(m.group(1)), line=n)


def parse_trace(text: str, path: str = "<trace>") -> T.Trace:
    """Parse a trace; raise :class:`ParseFailure` (with a span) on bad input. Lines of
    the common operations are read directly; a trace with any other line goes through
    the grammar whole (same result, property-tested)."""
    was_enabled = gc.isenabled()
    gc.disable()  # only acyclic objects are made: a collection would scan them all again
    try:
        return T.Trace(path, tuple(_read(text)))
    finally:
        if was_enabled:
            gc.enable()


def _read(text: str) -> list[T.Op]:
    ops: list[T.Op] = []
    for n, raw in _lines(text):
        line = strip_comment(raw)
        if not line:
            continue
        op = None if _ODD_SPACE.search(raw) else _fast_line(line, n)
        if op is None:
            op = _parse_line(raw, n)
        elif isinstance(op, T.Step) and op.render() != line:
            op = replace(op, text=line)  # else the canonical text: T.source_text renders it
        ops.append(op)
    return ops


def _lines(text: str) -> Iterator[tuple[int, str]]:
    """(number, line) without a list of every line: a trace of a million lines is read
    in memory proportional to its operations, not to copies of its text (issue 28)."""
    start, n = 0, 1
    find = text.find
    while start <= len(text):
        end = find("\n", start)
        if end < 0:
            end = len(text)
        line = text[start:end]
        yield n, line[:-1] if line.endswith("\r") else line
        start, n = end + 1, n + 1


def _parse_line(raw: str, n: int) -> T.Op:
    """One line through the grammar (a trace holds one statement per line: the grammar's
    strings and tokens never span lines), its errors placed on line ``n``."""
    parser = _parser()
    try:
        tree = parser.parse(raw + "\n")
    except UnexpectedInput as err:
        f = failure_from_lark(parser, err, raw)
        raise ParseFailure(f.message, Span(n, f.span.col, n, f.span.end_col), f.hint) \
            from None
    try:
        stmts = [st for st in tree.children if isinstance(st, Tree)]
        op: T.Op = _Build().transform(stmts[0])
    except VisitError as err:
        if isinstance(err.orig_exc, ParseFailure):
            f = err.orig_exc
            col = _column_of(raw, err)
            raise ParseFailure(f.message, Span(n, col, n, max(col + 1, len(raw) + 1)),
                               f.hint) from None
        raise ParseFailure(f"malformed input: {err.orig_exc}", Span(n, 1, n, 2)) from None
    return replace(op, line=n, text=strip_comment(raw))


def _column_of(raw: str, err: VisitError) -> int:
    """Where the failing rule's tokens start on the line (1 when unknown)."""
    obj = getattr(err, "obj", None)
    meta = getattr(obj, "meta", None)
    col = getattr(meta, "column", None) if meta is not None and not meta.empty else None
    if col is None and obj is not None:
        toks = [t for t in getattr(obj, "children", []) if isinstance(t, Token)]
        col = toks[0].column if toks else None
    return int(col) if col else 1


def _parse_with_grammar(text: str, path: str) -> T.Trace:
    """The whole text through the grammar at once: the reference the line-by-line reader
    is bound to (tests/trace/test_fast_parse.py)."""
    parser = _parser()
    try:
        tree = parser.parse(text + "\n")
    except UnexpectedInput as err:
        raise failure_from_lark(parser, err, text) from None
    # the grammar's lines end at LF (CRLF too); splitlines would also split at \f, \v,
    # U+2028 ..., which end no line for the grammar
    lines = [x.removesuffix("\r") for x in text.split("\n")]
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
