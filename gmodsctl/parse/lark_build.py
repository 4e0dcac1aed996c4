"""The grammar's callbacks: lark's LALR parser with an embedded transformer builds the
model's objects directly (no parse tree), with spans from the tokens. Imported only when
a declaration is outside the fast readers' subset (:mod:`gmodsctl.parse.fast`), or for
the whole text when one does not parse (every error message is the grammar's)."""

from __future__ import annotations

from dataclasses import replace
from functools import cache
from typing import Any, cast

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedInput, VisitError

from gmodsctl._dataclass import dataclass
from gmodsctl.model import expr as E
from gmodsctl.model.lines import VIRTUAL
from gmodsctl.model.org import Agent, AgentType, Attribute, Gain, Named, Pmf, Role, Table
from gmodsctl.model.prop import Property
from gmodsctl.model.span import NO_SPAN, Meta, Span
from gmodsctl.model.spec import Param, Precedes, Trigger
from gmodsctl.model.types import PARAM_TYPES, ParamType
from gmodsctl.parse.errors import LimitExceeded, ParseFailure, failure_from_lark
from gmodsctl.parse.grammars import grammar_text, lark_parser
from gmodsctl.parse.literals import number, unquote
from gmodsctl.parse.nodes import MAX_AGENT_RANGE
from gmodsctl.parse.nodes import Clause as _Clause
from gmodsctl.parse.nodes import GoalNode as _GoalNode


def tok_span(t: Token) -> Span:
    return Span(t.line or 0, t.column or 0, t.end_line or 0, t.end_column or 0)


def span_of(*items: Any) -> Span:
    """The span from the first to the last item that has a position."""
    spans = [s for s in (_item_span(i) for i in items) if s is not None and s != NO_SPAN]
    if not spans:
        return NO_SPAN
    return spans[0].to(spans[-1])


def _item_span(item: Any) -> Span | None:
    if isinstance(item, Token):
        return tok_span(item)
    if isinstance(item, list | tuple):
        return span_of(*item) if item else None
    return getattr(item, "span", None)



@dataclass(frozen=True)
class _Annotations:
    meta: Meta


def _split_meta(c: list[Any]) -> tuple[Meta, list[Any]]:
    """A rule's leading annotations (if any) and the rest of its children."""
    if c and isinstance(c[0], _Annotations):
        return c[0].meta, c[1:]
    return (), c




class _Build(Transformer[Token, Any]):
    """Callbacks named after grammar rules; each returns a model object."""

    # ---- statements ---------------------------------------------------------------
    def start(self, c: list[Any]) -> list[Any]:
        return c

    def statements(self, c: list[Any]) -> list[Any]:
        return c

    def model_decl(self, c: list[Any]) -> tuple[str, str, Span, Meta]:
        meta, c = _split_meta(c)
        return ("model", str(c[1]), span_of(c[0], c[1]), meta)

    def annotations(self, c: list[tuple[str, str]]) -> _Annotations:
        return _Annotations(tuple(c))

    def annotation(self, c: list[Token]) -> tuple[str, str]:
        return (str(c[0])[1:], unquote(c[1]))

    def title(self, c: list[Token]) -> tuple[str, str, Span]:
        return ("title", unquote(c[1]), span_of(*c))

    def goal(self, c: list[Any]) -> _GoalNode:
        meta, c = _split_meta(c)
        kw, name, rest = c[0], c[1], c[2:]
        params: tuple[Param, ...] = ()
        decomp: str | None = None
        body: list[_GoalNode] = []
        body_span = NO_SPAN
        for item in rest:
            if isinstance(item, tuple) and item and isinstance(item[0], Param):
                params = item
            elif isinstance(item, str) and not isinstance(item, Token):
                decomp = item
            elif isinstance(item, _Clause):
                body = item.items
                body_span = item.span
        return _GoalNode(str(name), params, decomp, body, span_of(kw, name), body_span, meta)

    def decomp(self, c: list[Token]) -> str:
        return str(c[0])

    def params(self, c: list[Param]) -> tuple[Param, ...]:
        return tuple(c)

    def param(self, c: list[Any]) -> Param:
        """``k``, ``k in {...}``, ``k : TYPE``, ``k : number in [lo, hi]`` (issue 26)."""
        meta, c = _split_meta(c)
        name, rest = c[0], c[1:]
        ptype: ParamType = "string"
        domain: tuple[str, ...] | None = None
        bounds: tuple[float, float] | None = None
        last: Token = name
        for part in rest:
            if part[0] == "type":
                tok = part[1]
                if str(tok) not in PARAM_TYPES:
                    raise ParseFailure(
                        f"unknown parameter type '{tok}'; expected one of "
                        f"{', '.join(PARAM_TYPES)}", tok_span(tok),
                        "write `k : number in [0, 100]`, `k : int`, `k : bool`, or "
                        "`k in {\"A\", \"B\"}` for a string with a finite domain")
                ptype = cast(ParamType, str(tok))
                last = tok
            elif part[0] == "set":
                domain, last = part[1], part[2]
            else:
                bounds, last = part[1], part[2]
        span = tok_span(name) if last is name else span_of(name, last)
        if domain is not None and ptype != "string":
            raise ParseFailure(f"key '{name}' is {ptype}: a finite domain {{...}} is for "
                               "strings", span, f"write `{name} : {ptype} in [lo, hi]`")
        if bounds is not None:
            if ptype not in ("number", "int"):
                raise ParseFailure(f"key '{name}': a range [lo, hi] needs `: number` or "
                                   "`: int`", span, f"write `{name} : number in [lo, hi]`")
            if bounds[0] > bounds[1]:
                raise ParseFailure(f"key '{name}': the range [{bounds[0]:g}, {bounds[1]:g}] "
                                   "is empty (lo > hi)", span)
            if ptype == "int" and not all(float(b).is_integer() for b in bounds):
                raise ParseFailure(f"key '{name}' is int: its range needs whole numbers",
                                   span)
        return Param(str(name), domain, span, meta, ptype, bounds)

    def param_type(self, c: list[Token]) -> tuple[str, Token]:
        return ("type", c[0])

    def param_set(self, c: list[Token]) -> tuple[str, tuple[str, ...], Token]:
        return ("set", tuple(unquote(t) for t in c), c[-1])

    def param_range(self, c: list[Any]) -> tuple[str, tuple[float, float], Any]:
        return ("range", (float(c[0]), float(c[1])), c[2])

    def goal_body(self, c: list[Any]) -> _Clause:
        return _Clause("body", [g for g in c if isinstance(g, _GoalNode)], span_of(c[0], c[-1]))

    def trigger(self, c: list[Any]) -> Trigger:
        meta, c = _split_meta(c)
        kw, event = c[0], c[1]
        key_toks: list[Token]
        if len(c) == 6:
            key_toks = c[2]
            source, arrow, target = c[3], c[4], c[5]
        else:
            key_toks = []
            source, arrow, target = c[2], c[3], c[4]
        return Trigger(str(event), tuple(str(k) for k in key_toks), str(source), str(target),
                       str(arrow) == "->", span_of(kw, target), tok_span(source),
                       tok_span(target), meta, tok_span(event),
                       tuple(tok_span(k) for k in key_toks))

    def trigger_keys(self, c: list[Token | None]) -> list[Token]:
        return [t for t in c if t is not None]

    def precedes(self, c: list[Token]) -> list[Precedes]:
        before = c[0]
        return [Precedes(str(before), str(a), span_of(before, a), tok_span(a)) for a in c[1:]]

    # ---- organization ---------------------------------------------------------------
    def capability_decl(self, c: list[Any]) -> list[Named]:
        meta, c = _split_meta(c)
        return [Named(str(t), tok_span(t), meta) for t in c[1:]]

    def characteristic_decl(self, c: list[Token]) -> list[_Clause]:
        return [_Clause("characteristic", [Named(str(t), tok_span(t)) for t in c[1:]])]

    def attr_kind(self, c: list[Token]) -> tuple[str, str]:
        return ("kind", str(c[0]))

    def attr_better(self, c: list[Token]) -> tuple[str, str]:
        return ("better", str(c[0]))

    def attribute_decl(self, c: list[Any]) -> list[Attribute]:
        names = [t for t in c[1:] if isinstance(t, Token)]
        kind = next(t[1] for t in c if isinstance(t, tuple) and t[0] == "kind")
        better = next((t[1] for t in c if isinstance(t, tuple) and t[0] == "better"), "higher")
        return [Attribute(str(n), kind, better, tok_span(n)) for n in names]  # type: ignore[arg-type]

    def table_decl(self, c: list[Any]) -> Table:
        entries = tuple(e for e in c[2:] if e is not None)
        return Table(str(c[1]), entries, span_of(c[0], c[1]))

    def table_entry(self, c: list[Any]) -> tuple[Any, Any]:
        return (self._literal(c[0]), self._literal(c[1]))

    def _literal(self, x: Any) -> str | float:
        if isinstance(x, Token) and x.type == "STRING":
            return unquote(x)
        return float(x)

    def signed_number(self, c: list[Token]) -> float:
        return number(c[0])

    def neg_number(self, c: list[Token]) -> float:
        return -number(c[0])

    def pmf_decl(self, c: list[Any]) -> Pmf:
        kw, name, attr = c[0], c[1], c[2]
        utilizes: tuple[str, ...] = ()
        if len(c) == 5:
            utilizes = c[3]
        return Pmf(str(name), str(attr), utilizes, c[-1], span_of(kw, name))

    def utilizes(self, c: list[Token]) -> tuple[str, ...]:
        return tuple(str(t) for t in c)

    def role_decl(self, c: list[Any]) -> Role:
        meta, c = _split_meta(c)
        kw, name, clauses = c[0], c[1], c[2:]
        fields: dict[str, Any] = {"achieves": (), "requires": (), "needs": (), "uses": (),
                                  "contains": (), "gains": ()}
        goodness = None
        spans: dict[str, Span] = {}
        name_spans: list[tuple[str, str, Span]] = []
        for cl in clauses:
            if cl.kind == "goodness":
                goodness = cl.items[0]
            else:
                fields[cl.kind] = fields[cl.kind] + tuple(cl.items)
                name_spans += [(cl.kind, n, s) for n, s in cl.name_spans]
            spans.setdefault(cl.kind, cl.span)
        return Role(str(name), goodness=goodness, span=span_of(kw, name), meta=meta,
                    name_spans=tuple(name_spans), **fields)

    def _names(self, kind: str, c: list[Token]) -> _Clause:
        return _Clause(kind, [str(t) for t in c], span_of(*c),
                       [(str(t), tok_span(t)) for t in c])

    def achieves(self, c: list[Token]) -> _Clause:
        return self._names("achieves", c)

    def requires(self, c: list[Token]) -> _Clause:
        return self._names("requires", c)

    def needs(self, c: list[Token]) -> _Clause:
        return self._names("needs", c)

    def uses(self, c: list[Token]) -> _Clause:
        return self._names("uses", c)

    def contains(self, c: list[Any]) -> _Clause:
        return _Clause("contains", c)

    def goodness(self, c: list[Any]) -> _Clause:
        return _Clause("goodness", c, span_of(*c))

    def gains(self, c: list[Gain]) -> _Clause:
        return _Clause("gains", c)

    def gain(self, c: list[Any]) -> Gain:
        when = c[2] if len(c) > 2 else None
        return Gain(str(c[0]), c[1], when, tok_span(c[0]))

    def assignment(self, c: list[Any]) -> tuple[str, float]:
        return (str(c[0]), c[1])

    def possesses(self, c: list[Any]) -> _Clause:
        return _Clause("possesses", c)

    def has(self, c: list[Any]) -> _Clause:
        return _Clause("has", c)

    def _values(self, clauses: list[_Clause]) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
        pos: list[Any] = []
        has: list[Any] = []
        for cl in clauses:
            (pos if cl.kind == "possesses" else has).extend(cl.items)
        return tuple(pos), tuple(has)

    def agenttype_decl(self, c: list[Any]) -> AgentType:
        pos, has = self._values(c[2:])
        return AgentType(str(c[1]), pos, has, span_of(c[0], c[1]))

    def agent_body(self, c: list[_Clause]) -> _Clause:
        return _Clause("agent_body", c)

    def agent_type(self, c: list[Token]) -> tuple[str, Token]:
        return ("type", c[0])

    def agent_decl(self, c: list[Any]) -> list[Agent]:
        body: list[_Clause] = []
        if isinstance(c[-1], _Clause):
            body = c[-1].items
            c = c[:-1]
        type_tok: Token | None = None
        if isinstance(c[-1], tuple):
            type_tok = c[-1][1]
            c = c[:-1]
        pos, has = self._values(body)
        return [Agent(str(n), str(type_tok) if type_tok is not None else None, pos, has,
                      tok_span(n), tok_span(type_tok) if type_tok is not None else NO_SPAN)
                for n in c[1:]]

    def agents_decl(self, c: list[Any]) -> list[Agent]:
        body: list[_Clause] = []
        if isinstance(c[-1], _Clause):
            body = c[-1].items
            c = c[:-1]
        type_tok: Token | None = None
        if isinstance(c[-1], tuple):
            type_tok = c[-1][1]
            c = c[:-1]
        _, base, lo, hi = c
        if int(hi) - int(lo) + 1 > MAX_AGENT_RANGE:
            raise LimitExceeded(f"the range {base}[{lo}..{hi}] declares {int(hi) - int(lo) + 1:,} "
                          f"agents; the limit is {MAX_AGENT_RANGE:,}", span_of(base, hi),
                          "declare fewer agents")
        pos, has = self._values(body)
        return [Agent(f"{base}{i}", str(type_tok) if type_tok is not None else None, pos, has,
                      span_of(base, hi), tok_span(type_tok) if type_tok is not None else NO_SPAN)
                for i in range(int(lo), int(hi) + 1)]

    # ---- expressions -------------------------------------------------------------------
    def num(self, c: list[Token]) -> E.Num:
        return E.Num(number(c[0]), tok_span(c[0]))

    def string(self, c: list[Token]) -> E.Str:
        return E.Str(unquote(c[0]), tok_span(c[0]))

    def ref(self, c: list[Token]) -> E.Ref:
        return E.Ref(tuple(str(t) for t in c), span_of(c[0], c[-1]))

    def index(self, c: list[Any]) -> E.Index:
        return E.Index(str(c[0]), c[1], span_of(c[0], c[1]))

    def call(self, c: list[Any]) -> E.Call:
        args = tuple(a for a in c[1:] if a is not None)
        return E.Call(str(c[0]), args, span_of(c[0], *args))

    def sum_(self, c: list[Any]) -> E.Sum:
        return E.Sum(str(c[0]), str(c[1]), c[2], span_of(c[0], c[2]))

    def count(self, c: list[Any]) -> E.Count | E.CountOf:
        x = c[0]
        if isinstance(x, E.Ref) and len(x.path) == 1:
            return E.Count(x.path[0], x.span)
        return E.CountOf(x, x.span)

    def is_(self, c: list[Any]) -> E.Is:
        return E.Is(c[0], str(c[1]), span_of(c[0], c[1]), tok_span(c[1]))

    def is_not(self, c: list[Any]) -> E.Not:
        """``x is not STATE``: sugar for ``not (x is STATE)``."""
        inner = E.Is(c[0], str(c[1]), span_of(c[0], c[1]), tok_span(c[1]))
        return E.Not(inner, inner.span)

    def quant(self, c: list[Any]) -> E.Quant:
        kind, *names, domain, body = c
        return E.Quant(str(kind), tuple(str(n) for n in names), str(domain), body,
                       span_of(kind, body), tok_span(domain))

    # ---- properties ----------------------------------------------------------------------
    def property_decl(self, c: list[Any]) -> Property:
        meta, c = _split_meta(c)
        kw, name, body, *rest = c
        kind, expr, n, cap, detail, *fair = body
        assuming = tuple(rest[0]) if rest and rest[0] is not None else ()
        return Property(str(name), kind, expr, n, cap, tok_span(kw).to(detail),
                        tok_span(name), detail, meta, fairness=fair[0] if fair else None,
                        assuming=assuming)

    def assuming(self, c: list[Any]) -> list[str]:
        return [str(t) for t in c]

    def eventually(self, c: list[Any]) -> tuple[Any, ...]:
        fair = c[2] if len(c) > 2 else None
        return ("eventually", c[1], None, None, span_of(c[0], c[1]), fair)

    def leads(self, c: list[Any]) -> tuple[Any, ...]:
        body = c[0]
        fair = c[1] if len(c) > 1 else None
        return ("leadsto", body, None, None, body.span, fair)

    def leads_body(self, c: list[Any]) -> E.Expr:
        if len(c) == 1:
            return c[0]          # type: ignore[no-any-return]
        kind, *names, domain, core = c
        return E.Quant(str(kind), tuple(str(n) for n in names), str(domain), core,
                       span_of(kind, core), tok_span(domain))

    def leads_core(self, c: list[Any]) -> E.Expr:
        a, b = c
        return E.Binary("leads to", a, b, a.span.to(b.span))

    def fairness(self, c: list[Any]) -> str:
        return str(c[0])

    def lemma_decl(self, c: list[Any]) -> Property:
        p = self.property_decl(c)
        return replace(p, lemma=True)

    def temporal(self, c: list[Any]) -> tuple[Any, ...]:
        return (str(c[0]), c[1], None, None, span_of(c[0], c[1]))

    def robust_agents(self, c: list[Token]) -> tuple[Any, ...]:
        return ("robust", None, int(c[0]), None, span_of(c[0], c[1]))

    def robust_capability(self, c: list[Token]) -> tuple[Any, ...]:
        return ("robust", None, None, str(c[1]), tok_span(c[1]))

    def default(self, c: list[Any]) -> E.Default:
        return E.Default(c[0], c[1], span_of(c[0], c[1]))

    def neg(self, c: list[Any]) -> E.Neg:
        return E.Neg(c[0], c[0].span)

    def not_(self, c: list[Any]) -> E.Not:
        return E.Not(c[0], c[0].span)

    def if_expr(self, c: list[Any]) -> E.If:
        return E.If(c[0], c[1], c[2], span_of(c[0], c[2]))

    def let_expr(self, c: list[Any]) -> E.Let:
        return E.Let(tuple(c[:-1]), c[-1], span_of(c[0][1], c[-1]))

    def binding(self, c: list[Any]) -> tuple[str, Any]:
        return (str(c[0]), c[1])


def _binary(op: str) -> Any:
    def build(self: _Build, c: list[Any]) -> E.Binary:
        return E.Binary(op, c[0], c[1], span_of(c[0], c[1]))

    return build


for _name, _op in [("implies", "=>"), ("or_", "or"), ("and_", "and"), ("eq", "=="),
                   ("ne", "!="), ("lt", "<"), ("le", "<="), ("gt", ">"), ("ge", ">="),
                   ("add", "+"), ("sub", "-"), ("mul", "*"), ("div", "/")]:
    setattr(_Build, _name, _binary(_op))


@cache
def _parser() -> Lark:
    text = grammar_text("gmods.lark")
    return lark_parser("gmods.lark", text, parser="lalr", transformer=_Build(),
                       maybe_placeholders=True)


@cache
def bare_chunk_parser() -> Lark:
    """Tree-building, with positions, for one declaration chunk (the symbol index of an
    edited document re-parses only the chunks that changed)."""
    return Lark(grammar_text("gmods.lark"), parser="lalr", propagate_positions=True,
                start=["start", "statements"])


@cache
def bare_parser() -> Lark:
    """The baseline for benchmarks: the same grammar, tree-building, with positions."""
    return Lark(grammar_text("gmods.lark"), parser="lalr", propagate_positions=True)


@cache
def _chunk_parser() -> Lark:
    text = grammar_text("gmods.lark")
    return lark_parser("gmods.lark-chunks", text, parser="lalr", transformer=_Build(),
                       maybe_placeholders=True, start=["start", "statements"])


def parse_chunk(chunk: str, line: int, first: bool) -> list[Any] | None:
    """One declaration chunk's statements (the text padded to its line), or None when it
    does not parse. At a read line (gmodsctl/model/lines.py: billions) the chunk is read
    at line 1 and its spans moved there (gmodsctl/parse/shift.py: equal, tested)."""
    far = line >= VIRTUAL
    try:
        got: list[Any] = _chunk_parser().parse(  # type: ignore[assignment]
            chunk if far else "\n" * (line - 1) + chunk,
            start="start" if first else "statements")
    except (UnexpectedInput, VisitError, RecursionError):
        return None
    except ParseFailure as err:       # a limit: where the chunk stands
        if not far:
            raise
        sp = err.span
        raise type(err)(err.message, Span(sp[0] + line - 1, sp[1], sp[2] + line - 1, sp[3])
                        if sp[0] else sp, err.hint) from None
    if far:
        from gmodsctl.parse.shift import Shift

        return Shift(line - 1)(got)  # type: ignore[no-any-return]
    return got


def first_failure(segment: str, line: int, first: bool, whole: str
                  ) -> tuple[ParseFailure, bool] | None:
    """The error a whole-text parse meets in ``segment`` (the text from a piece at
    ``line``, at a piece boundary: what comes before parses, statement by statement),
    and whether it is at the segment's end (a longer segment may place it elsewhere);
    None when the segment parses. The same grammar, lexer and words as
    :func:`parse_statements`' (tested equal over random edits)."""
    from lark.exceptions import UnexpectedEOF, UnexpectedToken

    from gmodsctl.parse.errors import failure_from_lark

    parser = _chunk_parser()
    padded = "\n" * (line - 1) + segment
    try:
        parser.parse(padded, start="start" if first else "statements")
    except UnexpectedInput as err:
        at_end = isinstance(err, UnexpectedEOF) or (
            isinstance(err, UnexpectedToken) and err.token.type == "$END")
        return failure_from_lark(parser, err, padded, whole), at_end
    except VisitError as err:
        if isinstance(err.orig_exc, ParseFailure):
            return err.orig_exc, False
        return None
    except RecursionError:
        return None
    return None


def parse_statements(text: str) -> list[Any]:
    """The whole text's statements; ParseFailure in words on bad input."""
    parser = _parser()
    try:
        statements: list[Any] = parser.parse(text)  # type: ignore[assignment]
    except UnexpectedInput as err:
        raise failure_from_lark(parser, err, text) from None
    except VisitError as err:  # a callback failed: still the input's fault
        if isinstance(err.orig_exc, ParseFailure):
            raise err.orig_exc from None
        raise ParseFailure(f"malformed input: {err.orig_exc}", Span(1, 1, 1, 2)) from None
    return statements
