"""Parsing ``.trace`` files (grammar/trace.lark) into :class:`~gmodsctl.trace.ops.Trace`."""

from __future__ import annotations

from dataclasses import replace
from functools import cache
from typing import Any

from lark import Lark, Token, Transformer, Tree
from lark.exceptions import UnexpectedInput

from gmodsctl.parse.errors import ParseFailure, failure_from_lark
from gmodsctl.parse.gmods import unquote
from gmodsctl.parse.grammars import grammar_text
from gmodsctl.trace import ops as T


def strip_comment(line: str) -> str:
    """The line without a trailing ``//`` comment (not inside a string)."""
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


def _kvs(x: Any) -> tuple[tuple[str, str], ...]:
    return tuple(x) if x else ()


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

    def start_stmt(self, c: list[Any]) -> T.Op:
        return T.Start(_kvs(c[0]))

    def assign(self, c: list[Any]) -> T.Op:
        return T.Assign(str(c[0]), str(c[1]), str(c[2]) if c[2] is not None else None,
                        line=c[0].line)

    def unassign(self, c: list[Token]) -> T.Op:
        return T.Unassign(str(c[0]), str(c[1]), line=c[0].line or 0)

    def event(self, c: list[Any]) -> T.Op:
        return T.Event(str(c[0]), _kvs(c[1]), str(c[2]), line=c[0].line)

    def achieve(self, c: list[Token]) -> T.Op:
        return T.Achieve(str(c[0]), line=c[0].line or 0)

    def fail(self, c: list[Token]) -> T.Op:
        return T.Fail(str(c[0]), line=c[0].line or 0)

    def modify(self, c: list[Any]) -> T.Op:
        return T.Modify(str(c[0]), _kvs(c[1]), line=c[0].line)

    def create(self, c: list[Any]) -> T.Op:
        return T.Create(str(c[0]), _kvs(c[1]), str(c[2]), line=c[0].line)

    def remove(self, c: list[Token]) -> T.Op:
        return T.Remove(str(c[0]), line=c[0].line or 0)

    def agent_clause(self, c: list[Any]) -> tuple[str, list[tuple[str, float]]]:
        return (str(c[0]), c[1:])

    def agent_values(self, c: list[Any]) -> list[Any]:
        return c

    def add_agent(self, c: list[Any]) -> T.Op:
        pos: list[tuple[str, float]] = []
        has: list[tuple[str, float]] = []
        for kind, items in c[2] or []:
            (pos if kind == "possesses" else has).extend(items)
        return T.AddAgent(str(c[0]), str(c[1]) if c[1] is not None else None, tuple(pos),
                          tuple(has), line=c[0].line)

    def remove_agent(self, c: list[Token]) -> T.Op:
        return T.RemoveAgent(str(c[0]), line=c[0].line or 0)

    def set_stmt(self, c: list[Token]) -> T.Op:
        return T.SetValue(str(c[0]), str(c[1]), str(c[2]), float(c[3]), line=c[0].line or 0)

    def allocate(self, c: list[Any]) -> T.Op:
        return T.Allocate(str(c[0]) if c[0] is not None else "greedy",
                          int(c[1]) if c[1] is not None else None)

    def reorganize_with(self, c: list[Token]) -> T.Op:
        return T.Reorganize(str(c[0]), line=c[0].line or 0)

    def reorganize_off(self, c: list[Token]) -> T.Op:
        return T.Reorganize(None)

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
    return Lark(grammar_text("trace.lark"), parser="lalr", maybe_placeholders=True,
                propagate_positions=True)


def parse_trace(text: str, path: str = "<trace>") -> T.Trace:
    """Parse a trace; raise :class:`ParseFailure` (with a span) on bad input."""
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
