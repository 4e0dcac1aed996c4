"""The trace grammar's callbacks (grammar/trace.lark): the lines the fast path of
:mod:`gmodsctl.trace.parse` does not take, and the whole-text reference reading."""

from __future__ import annotations

from dataclasses import replace
from functools import cache
from typing import Any

from lark import Lark, Token, Transformer, Tree
from lark.exceptions import UnexpectedInput, VisitError

from gmodsctl.model.span import Span
from gmodsctl.parse.errors import ParseFailure, failure_from_lark
from gmodsctl.parse.grammars import grammar_text, lark_parser
from gmodsctl.parse.literals import unquote
from gmodsctl.trace import ops as T
from gmodsctl.trace.lines import strip_comment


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


def parse_line(raw: str, n: int) -> T.Op:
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


def parse_with_grammar(text: str, path: str) -> T.Trace:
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
