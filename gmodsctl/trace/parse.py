"""Parsing ``.trace`` files (grammar/trace.lark) into :class:`~gmodsctl.trace.ops.Trace`."""

from __future__ import annotations

import gc
import sys
from collections.abc import Iterator
from dataclasses import replace

from gmodsctl import _regex
from gmodsctl.parse.errors import ParseFailure
from gmodsctl.parse.grammars import grammar_text
from gmodsctl.parse.literals import unquote
from gmodsctl.trace import ops as T
from gmodsctl.trace.lines import strip_comment

_ODD_SPACE = _regex.compile(r"[^\S \t\n]")
_KEYWORDS = frozenset(_regex.compile(r'"([a-z]+)"').findall(grammar_text("trace.lark")))
_ID = r"[A-Za-z_][A-Za-z0-9_]*"
_INST = rf"{_ID}\[[0-9]+\]"
_VAL = r'"(?:[^"\\\n]|\\.)*"|-?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?|' + _ID
_KV = _regex.compile(rf"[ \t\f]*({_ID})[ \t\f]*=[ \t\f]*({_VAL})[ \t\f]*(?:,|$)")
_FAST = {
    "event": _regex.compile(rf"event[ \t\f]+({_ID})[ \t\f]*(?:\((.*)\))?[ \t\f]*by[ \t\f]+"
                        rf"({_INST})"),
    "modify": _regex.compile(rf"modify[ \t\f]+({_INST})[ \t\f]+(.+)"),
    "achieve": _regex.compile(rf"achieve[ \t\f]+({_INST})"),
    "fail": _regex.compile(rf"fail[ \t\f]+({_INST})"),
    "start": _regex.compile(r"start(?:[ \t\f]+(.*))?"),
    "model": _regex.compile(r'model[ \t\f]*("(?:[^"\\\n]|\\.)*")'),
    "semantics": _regex.compile(r"semantics[ \t\f]+([A-Za-z_][A-Za-z0-9_.-]*)"),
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
    """One line through the grammar (gmodsctl/trace/grammar_read.py: lark is imported
    only for a line the fast path does not take)."""
    from gmodsctl.trace import grammar_read

    return grammar_read.parse_line(raw, n)


def _parse_with_grammar(text: str, path: str) -> T.Trace:
    """The whole text through the grammar: the reference the reader is bound to."""
    from gmodsctl.trace import grammar_read

    return grammar_read.parse_with_grammar(text, path)


__all__ = ["ParseFailure", "parse_trace", "strip_comment"]
