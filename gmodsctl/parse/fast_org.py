"""The fast reader's second half: the organization's declarations and the expression
language (issue 24: a 10,000-goal model's roles were most of what still went to lark).

Capabilities, attributes, characteristics, tables, PMFs, roles, agent types, agents and
the title, with goodness, PMF and gain expressions, read by recursive descent over the
grammar's precedence levels (grammar/gmods.lark) into exactly the objects and spans the
grammar's callbacks (:class:`gmodsctl.parse.gmods._Build`) give, or None at the first
thing outside the subset - an annotation, a string with an escape, a name the grammar
spells (``agent``, ``goal`` and ``role`` only where an expression reads them), a number
outside the doubles, a property, deep nesting, any syntax error - and lark reads the
chunk. ``tests/parse/test_fast.py`` compares both on every model, spans included.
"""

from __future__ import annotations

import math
from sys import intern as _intern
from typing import Any

from gmodsctl import _regex
from gmodsctl.model import expr as E
from gmodsctl.model.org import Agent, AgentType, Attribute, Gain, Named, Pmf, Role, Table
from gmodsctl.model.prop import Property
from gmodsctl.model.span import NO_SPAN, Span
from gmodsctl.parse.nodes import MAX_AGENT_RANGE, Clause

_new = tuple.__new__   # a Span without the named tuple's __new__ (half the cost)

_TOKEN = _regex.compile(r'(//[^\n]*)|(@?[A-Za-z_][A-Za-z0-9_]*)|(\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)'
                    r'|("[^"\\\n]*")|(\.\.|==|!=|<=|>=|=>|->|[-+*/?.\[\](){},:=<>])|(\S)')
"""Per line: a comment, a name, a number, a string without escapes, an operator or
punctuation, or anything else (give up)."""

KEYWORDS = frozenset({"title", "capability", "attribute", "characteristic", "table", "pmf",
                      "role", "agenttype", "agent", "agents", "property", "lemma"})
"""The declarations this reader takes (a chunk that starts with another goes elsewhere)."""
_CONTEXT = frozenset({"agent", "goal", "role"})
"""Words the grammar spells that an expression reads as names (``agent.fatigue``,
``a.goal.type``, ``role.c``): no keyword can stand where a name of an expression does."""
CONTEXT_NAMES = frozenset({"agent", "goal", "assignments", "spec", "goals", "leaves"})
"""Names an expression reads that are not symbols of the model (the index skips them)."""
IDENT = _regex.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_CMP = {"==": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}
_LEVEL = {**{k: 4 for k in _CMP}, "+": 5, "-": 5, "*": 6, "/": 6}
"""The binary operators' precedence levels (:meth:`Reader.climb`); ``or`` 1, ``and`` 2."""


class Tk(str):
    """A name with its place, read as the index's walk reads a lark token."""

    line: int
    column: int
    end_line: int
    end_column: int

    @classmethod
    def of(cls, t: Tok) -> Tk:
        k = cls(t[1])
        k.line, k.column, k.end_line, k.end_column = t[2], t[3], t[2], t[3] + len(t[1])
        return k
MAX_DEPTH = 40
"""Nesting beyond this goes to lark (which also reports the grammar's nesting limits)."""

Tok = tuple[str, str, int, int]


class GiveUp(Exception):
    pass


def tokens(text: str, line: int) -> list[Tok] | None:
    out: list[Tok] = []
    add = out.append
    for n, row in enumerate(text.split("\n"), line):
        for m in _TOKEN.finditer(row):
            comment, name, number, string, op, other = m.groups()
            if comment is not None:
                continue
            if other is not None or op == "->":
                return None
            col = m.start() + 1
            if name is not None:     # a name is written many times: one string each
                add(("annotation" if name[0] == "@" else "name", _intern(name), n, col))
            elif number is not None:
                add(("number", number, n, col))
            elif string is not None:
                add(("string", string, n, col))
            else:
                add((op, op, n, col))
    return out


def _span(t: Tok) -> Span:
    return _new(Span, (t[2], t[3], t[2], t[3] + len(t[1])))


def _of(a: Any, b: Any) -> Span:
    """``span_of(a, b)`` of the callbacks: from the first item's start to the last's end."""
    sa = _span(a) if isinstance(a, tuple) else a.span
    sb = _span(b) if isinstance(b, tuple) else b.span
    return sa.to(sb)


def _number(t: Tok) -> float:
    value = float(t[1])
    if not math.isfinite(value):
        raise GiveUp                 # lark reports it
    return value


class Reader:
    def __init__(self, toks: list[Tok], reserved: frozenset[str], symbols: bool = False
                 ) -> None:
        self.toks = toks
        self.i = 0
        self.reserved = reserved
        self.depth = 0
        self.symbols = symbols
        """Also collect the index's occurrences, as its walk of lark's tree finds them
        (gmodsctl.parse.symbols._Walk), in ``out`` and ``pending``."""
        self.out: list[tuple[str, str, Span, bool, str | None]] = []
        self.pending: list[tuple[str, Any, str | None]] = []
        self.env: dict[str, str] = {}
        self.result: list[Any] = []
        """The statements read (:func:`read_symbols`)."""

    # ---- the index's occurrences ----------------------------------------------------------
    def occ(self, kind: str, t: Tok, definition: bool = False, scope: str | None = None
            ) -> None:
        if self.symbols:
            self.out.append((kind, t[1], _span(t), definition, scope))

    def pend(self, hint: str, t: Tok) -> None:
        if self.symbols:
            self.pending.append((hint, Tk.of(t), None))

    def strings(self, t: Tok) -> None:
        """A string whose text is a name may stand for a goal (resolved later)."""
        if self.symbols and len(t[1]) > 2 and IDENT.match(t[1][1:-1]):
            self.pending.append(("goal-string", Tk.of(("name", t[1][1:-1], t[2], t[3] + 1)),
                                 None))

    def bind(self, t: Tok, domain: str | None) -> None:
        if not self.symbols:
            return
        scope = f"{t[2]}:{t[3]}"
        self.occ("variable", t, True, scope)
        self.env = dict(self.env)
        self.env[t[1]] = scope
        if domain is not None:
            self.env[f"{t[1]}#domain"] = domain

    # ---- tokens -------------------------------------------------------------------------
    def peek(self, k: int = 0) -> Tok | None:
        try:
            return self.toks[self.i + k]
        except IndexError:
            return None

    def at(self, kind: str, text: str | None = None) -> bool:
        try:
            t = self.toks[self.i]
        except IndexError:
            return False
        return t[0] == kind and (text is None or t[1] == text)

    def take(self, kind: str) -> Tok:
        try:
            t = self.toks[self.i]
        except IndexError:
            raise GiveUp from None
        if t[0] != kind:
            raise GiveUp
        self.i += 1
        return t

    def word(self, text: str) -> Tok:
        t = self.take("name")
        if t[1] != text:
            raise GiveUp
        return t

    def name(self) -> Tok:
        t = self.take("name")
        if t[1] in self.reserved:
            raise GiveUp
        return t

    def names(self, kind: str | None = None, definition: bool = False) -> list[Tok]:
        """``NAME ("," NAME)*``; with ``kind``, each an occurrence of that kind."""
        toks, reserved = self.toks, self.reserved
        end = len(toks)
        out: list[Tok] = []
        while True:
            if self.i >= end:
                raise GiveUp
            t = toks[self.i]
            if t[0] != "name" or t[1] in reserved:
                raise GiveUp
            out.append(t)
            self.i += 1
            if self.i < end and toks[self.i][0] == ",":
                self.i += 1
                continue
            break
        if kind is not None and self.symbols:
            self.out.extend([(kind, t[1], _span(t), definition, None) for t in out])
        return out

    # ---- declarations -------------------------------------------------------------------
    def annotations(self) -> tuple[tuple[str, str], ...]:
        out = []
        while self.at("annotation"):
            a = self.take("annotation")
            self.take("(")
            v = self.take("string")
            self.take(")")
            out.append((a[1][1:], v[1][1:-1]))
        return tuple(out)

    def statements(self) -> list[Any]:
        out: list[Any] = []
        while self.peek() is not None:
            meta = self.annotations()
            t = self.take("name")
            kind = t[1]
            if meta and kind not in ("capability", "role", "property", "lemma"):
                raise GiveUp             # the grammar takes no annotations there
            if kind in ("property", "lemma"):
                out.append(self.property(t, meta, kind == "lemma"))
            elif kind == "title":
                s = self.take("string")
                out.append(("title", s[1][1:-1], _of(t, s)))
            elif kind == "capability":
                out.append([Named(n[1], _span(n), meta)
                            for n in self.names("capability", True)])
            elif kind == "characteristic":
                out.append([Clause("characteristic", [Named(n[1], _span(n)) for n in
                                                       self.names("characteristic", True)])])
            elif kind == "attribute":
                out.append(self.attribute())
            elif kind == "table":
                out.append(self.table(t))
            elif kind == "pmf":
                out.append(self.pmf(t))
            elif kind == "role":
                out.append(self.role(t, meta))
            elif kind == "agenttype":
                name = self.name()
                self.occ("agenttype", name, True)
                pos, has = self.values(self.agent_clauses(True))
                out.append(AgentType(name[1], pos, has, _of(t, name)))
            elif kind == "agent":
                out.append(self.agent())
            elif kind == "agents":
                out.append(self.agents())
            else:
                raise GiveUp
        return out

    def attribute(self) -> list[Attribute]:
        names = self.names("attribute", True)
        self.take(":")
        kind = self.take("name")[1]
        if kind not in ("quality", "quantity", "unbounded"):
            raise GiveUp
        better = "higher"
        if self.at("name", "higher") or self.at("name", "lower"):
            better = self.take("name")[1]
        return [Attribute(n[1], kind, better, _span(n))  # type: ignore[arg-type]
                for n in names]

    def signed(self) -> float:
        if self.at("-"):
            self.take("-")
            return -_number(self.take("number"))
        return _number(self.take("number"))

    def literal(self) -> str | float:
        if self.at("string"):
            t = self.take("string")
            self.strings(t)
            return t[1][1:-1]
        return self.signed()

    def table(self, kw: Tok) -> Table:
        name = self.name()
        self.occ("table", name, True)
        self.take("=")
        self.take("{")
        entries: list[tuple[Any, Any]] = []
        if not self.at("}"):
            while True:
                k = self.literal()
                self.take(":")
                entries.append((k, self.literal()))
                if not self.at(","):
                    break
                self.take(",")
        self.take("}")
        return Table(name[1], tuple(entries), _of(kw, name))

    def pmf(self, kw: Tok) -> Pmf:
        name = self.name()
        self.occ("pmf", name, True)
        self.word("moderates")
        attr = self.name()
        self.occ("attribute", attr)
        utilizes: tuple[str, ...] = ()
        if self.at("name", "utilizes"):
            self.take("name")
            utilizes = tuple(n[1] for n in self.names("pmf"))
        self.take("=")
        self.env = {}
        return Pmf(name[1], attr[1], utilizes, self.expr(), _of(kw, name))

    def assignment(self, hint: str) -> tuple[str, float]:
        n = self.name()
        self.pend(hint, n)
        self.take("=")
        return (n[1], self.signed())

    def assignments(self, hint: str) -> list[tuple[str, float]]:
        out = [self.assignment(hint)]
        while self.at(","):
            self.take(",")
            out.append(self.assignment(hint))
        return out

    def role(self, kw: Tok, meta: tuple[tuple[str, str], ...] = ()) -> Role:
        name = self.name()
        self.occ("role", name, True)
        self.take("{")
        fields: dict[str, Any] = {"achieves": (), "requires": (), "needs": (), "uses": (),
                                  "contains": (), "gains": ()}
        goodness = None
        name_spans: list[tuple[str, str, Span]] = []
        while not self.at("}"):
            clause = self.take("name")[1]
            if clause in ("achieves", "requires", "needs", "uses"):
                ns = self.names()
                spans = [_span(n) for n in ns]
                if self.symbols:
                    kind = _ROLE_CLAUSE[clause]
                    self.out.extend([(kind, n[1], sp, False, None)
                                     for n, sp in zip(ns, spans, strict=True)])
                fields[clause] = fields[clause] + tuple(n[1] for n in ns)
                name_spans += [(clause, n[1], sp) for n, sp in zip(ns, spans, strict=True)]
            elif clause == "contains":
                fields["contains"] = fields["contains"] + tuple(self.assignments("valued"))
            elif clause == "goodness":
                self.take("=")
                self.env = {}
                goodness = self.expr()
            elif clause == "gains":
                gains = [self.gain()]
                while self.at(","):
                    self.take(",")
                    gains.append(self.gain())
                fields["gains"] = fields["gains"] + tuple(gains)
            else:
                raise GiveUp
        self.take("}")
        return Role(name[1], goodness=goodness, span=_of(kw, name), meta=meta,
                    name_spans=tuple(name_spans), **fields)

    def gain(self) -> Gain:
        n = self.name()
        self.pend("valued", n)
        self.take("=")
        value = self.signed()
        when = None
        if self.at("name", "when"):
            self.take("name")
            self.env = {}
            when = self.expr()
        return Gain(n[1], value, when, _span(n))

    def agent_clauses(self, required: bool) -> list[tuple[str, list[tuple[str, float]]]]:
        if not self.at("{"):
            if required:
                raise GiveUp
            return []
        self.take("{")
        out = []
        while not self.at("}"):
            kind = self.take("name")[1]
            if kind not in ("possesses", "has"):
                raise GiveUp
            out.append((kind, self.assignments("capability" if kind == "possesses"
                                                else "valued")))
        self.take("}")
        return out

    @staticmethod
    def values(clauses: list[tuple[str, list[tuple[str, float]]]]
               ) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
        pos: list[Any] = []
        has: list[Any] = []
        for kind, items in clauses:
            (pos if kind == "possesses" else has).extend(items)
        return tuple(pos), tuple(has)

    def agent(self) -> list[Agent]:
        names = self.names("agent", True)
        return self.agent_rest([(n[1], _span(n)) for n in names])

    def agents(self) -> list[Agent]:
        base = self.name()
        self.occ("agent", base, True)
        self.take("[")
        lo = self.take("number")
        self.take("..")
        hi = self.take("number")
        self.take("]")
        if not (lo[1].isdigit() and hi[1].isdigit()) or \
                int(hi[1]) - int(lo[1]) + 1 > MAX_AGENT_RANGE:
            raise GiveUp
        span = _of(base, hi)
        return self.agent_rest([(f"{base[1]}{i}", span)
                                for i in range(int(lo[1]), int(hi[1]) + 1)])

    def agent_rest(self, agents: list[tuple[str, Span]]) -> list[Agent]:
        """``(":" TYPE)? ("{" clauses "}")?`` after the agents' names."""
        type_tok = None
        if self.at(":"):
            self.take(":")
            type_tok = self.name()
            self.occ("agenttype", type_tok)
        pos, has = self.values(self.agent_clauses(False))
        kind = type_tok[1] if type_tok else None
        type_span = _span(type_tok) if type_tok else NO_SPAN
        return [Agent(name, kind, pos, has, span, type_span) for name, span in agents]

    # ---- properties (docs/properties.md) ------------------------------------------------
    def property(self, kw: Tok, meta: tuple[tuple[str, str], ...], lemma: bool) -> Property:
        name = self.name()
        self.occ("property", name, True)
        self.take(":")
        self.env = {}
        n: int | None = None
        cap: str | None = None
        fair: str | None = None
        t = self.peek()
        word = t[1] if t is not None and t[0] == "name" else None
        if word in ("always", "never") or (word == "possible" and not lemma):
            k = self.take("name")
            body: E.Expr | None = self.expr()
            kind, detail = k[1], _of(k, body)
        elif lemma:
            raise GiveUp
        elif word == "eventually":
            k = self.take("name")
            body = self.expr()
            kind, detail = "eventually", _of(k, body)
            fair = self.fairness()
        elif word == "robust":
            self.take("name")
            for w in ("against", "loss", "of"):
                self.word(w)
            kind, body = "robust", None
            if self.at("number"):
                count = self.take("number")
                if not count[1].isdigit():
                    raise GiveUp
                what = self.take("name")
                if what[1] not in ("agent", "agents"):
                    raise GiveUp
                n, detail = int(count[1]), _of(count, what)
            else:
                self.word("capability")
                c = self.name()
                self.occ("capability", c)
                cap, detail = c[1], _span(c)
        else:
            body = self.leads_body()
            kind, detail = "leadsto", body.span
            fair = self.fairness()
        assuming: tuple[str, ...] = ()
        if self.at("name", "assuming"):
            self.take("name")
            assuming = tuple(x[1] for x in self.names("property"))
        return Property(name[1], kind, body, n, cap,  # type: ignore[arg-type]
                        _span(kw).to(detail), _span(name), detail, meta, fairness=fair,
                        assuming=assuming, lemma=lemma)

    def fairness(self) -> str | None:
        if not self.at("name", "under"):
            return None
        self.take("name")
        f = self.take("name")
        if f[1] not in ("leaf", "event", "no"):
            raise GiveUp
        self.word("fairness")
        return f[1]

    def leads_body(self) -> E.Expr:
        if self.at("name", "forall"):
            kind = self.take("name")
            names = self.names()
            self.word("in")
            domain = self.name()
            self.take(":")
            self.quantified(names, domain)
            core = self.leads_core()
            return E.Quant(kind[1], tuple(x[1] for x in names), domain[1], core,
                           _of(kind, core), _span(domain))
        return self.leads_core()

    def leads_core(self) -> E.Expr:
        a = self.imp_expr()
        self.word("leads")
        self.word("to")
        b = self.imp_expr()
        return E.Binary("leads to", a, b, a.span.to(b.span))

    def imp_expr(self) -> E.Expr:
        left = self.or_expr()
        if self.at("=>"):
            self.take("=>")
            right = self.expr()
            return E.Binary("=>", left, right, _of(left, right))
        return left

    # ---- expressions (grammar/gmods.lark, loosest first) ---------------------------------
    def expr(self) -> E.Expr:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise GiveUp
        try:
            if self.at("name", "if"):
                self.take("name")
                c = self.expr()
                self.word("then")
                t = self.expr()
                self.word("else")
                o = self.expr()
                return E.If(c, t, o, _of(c, o))
            if self.at("name", "let"):
                self.take("name")
                saved = self.env
                bindings = [self.binding()]
                while self.at(","):
                    self.take(",")
                    bindings.append(self.binding())
                self.word("in")
                body = self.expr()
                self.env = saved
                return E.Let(tuple((n[1], v) for n, v in bindings), body,
                             _of(bindings[0][1], body))
            if self.at("name", "forall") or self.at("name", "exists"):
                kind = self.take("name")
                names = self.names()
                self.word("in")
                domain = self.name()
                self.take(":")
                saved = self.env
                self.quantified(names, domain)
                body = self.expr()
                self.env = saved
                return E.Quant(kind[1], tuple(x[1] for x in names), domain[1], body,
                               _of(kind, body), _span(domain))
            return self.imp_expr()
        finally:
            self.depth -= 1

    def binding(self) -> tuple[Tok, E.Expr]:
        n = self.name()
        self.take("=")
        value = self.expr()
        self.bind(n, None)      # the value reads the bindings before it only
        return n, value

    def quantified(self, names: list[Tok], domain: Tok) -> None:
        if domain[1] not in CONTEXT_NAMES:
            self.occ("goal", domain)
        for v in names:
            self.bind(v, domain[1])

    def or_expr(self) -> E.Expr:
        """The grammar's ``or_expr`` down to ``unary`` (``or``, ``and``, ``not``, the
        comparisons and ``is``, ``+ -``, ``* /``) by precedence climbing: one call per
        operand instead of one per level (what the levels' callbacks give, tested)."""
        return self.climb(1)

    def climb(self, least: int) -> E.Expr:
        """The expression of the levels from ``least`` down (1 ``or``, 2 ``and``, 3
        ``not``, 4 a comparison or ``is``, 5 ``+ -``, 6 ``* /``). As the grammar has it:
        ``not_expr`` is ``"not" not_expr | cmp``; ``cmp`` is an ``arith`` with one
        comparison or ``is`` at most; the rest are left-associative. ``closed``: the
        left side is no longer an ``arith`` (a ``not``, a comparison, ``and`` or ``or``
        was read at this level), so only ``and`` and ``or`` may follow it."""
        toks = self.toks
        n = len(toks)
        closed = False
        if least <= 3 and self.i < n and toks[self.i][0] == "name" and \
                toks[self.i][1] == "not":
            self.i += 1
            self.depth += 1
            if self.depth > MAX_DEPTH:
                raise GiveUp
            x = self.climb(3)
            self.depth -= 1
            left: E.Expr = E.Not(x, x.span)
            closed = True
        else:
            left = self.unary()
        while self.i < n:
            t = toks[self.i]
            kind = t[0]
            if kind == "name":
                word = t[1]
                level = 1 if word == "or" else 2 if word == "and" else \
                    4 if word == "is" else 0
            else:
                level = _LEVEL.get(kind, 0)
            if level < least or level == 0 or (closed and level > 2):
                break
            self.i += 1
            closed = True
            if level == 4:
                if kind == "name":         # x is [not] STATE
                    negated = self.at("name", "not")
                    if negated:
                        self.i += 1
                    state = self.name()
                    inner = E.Is(left, state[1], _of(left, state), _span(state))
                    left = E.Not(inner, inner.span) if negated else inner
                else:
                    right = self.climb(5)
                    left = E.Binary(_CMP[kind], left, right, _of(left, right))
                continue
            if level > 4:
                closed = False             # still an arith
            right = self.climb(level + 1)
            left = E.Binary(t[1], left, right, _of(left, right))
        return left

    def unary(self) -> E.Expr:
        """``"-" unary | dflt``; ``dflt`` is ``atom ("?" atom)*``."""
        toks = self.toks
        if self.i < len(toks) and toks[self.i][0] == "-":
            self.i += 1
            self.depth += 1
            if self.depth > MAX_DEPTH:
                raise GiveUp
            x = self.unary()
            self.depth -= 1
            return E.Neg(x, x.span)
        left = self.atom()
        while self.i < len(toks) and toks[self.i][0] == "?":
            self.i += 1
            right = self.atom()
            left = E.Default(left, right, _of(left, right))
        return left

    def expr_name(self) -> Tok:
        t = self.take("name")
        if t[1] in self.reserved and t[1] not in _CONTEXT:
            raise GiveUp
        return t

    def atom(self) -> E.Expr:
        toks, i = self.toks, self.i
        if i >= len(toks):
            raise GiveUp
        t = toks[i]
        if t[0] == "number":
            self.i += 1
            return E.Num(_number(t), _span(t))
        if t[0] == "string":
            self.i += 1
            self.strings(t)
            return E.Str(t[1][1:-1], _span(t))
        if t[0] == "(":
            self.take("(")
            x = self.expr()
            self.take(")")
            return x
        if t[0] != "name":
            raise GiveUp
        if t[1] == "sum":
            self.take("name")
            self.take("(")
            var = self.name()
            self.word("in")
            over = self.name()
            self.take(":")
            saved = self.env
            self.bind(var, over[1])
            body = self.expr()
            self.env = saved
            self.take(")")
            return E.Sum(var[1], over[1], body, _of(var, body))
        if t[1] == "count":
            self.take("name")
            self.take("(")
            x = self.expr()
            self.take(")")
            if isinstance(x, E.Ref) and len(x.path) == 1:
                return E.Count(x.path[0], x.span)
            return E.CountOf(x, x.span)
        head = self.expr_name()
        n = len(toks)
        after = toks[self.i][0] if self.i < n else None
        if after == "[":
            self.pend("table", head)
            self.take("[")
            key = self.expr()
            self.take("]")
            return E.Index(head[1], key, _of(head, key))
        if after == "(":
            self.take("(")
            args: list[E.Expr] = []
            if not self.at(")"):
                args.append(self.expr())
                while self.at(","):
                    self.take(",")
                    args.append(self.expr())
            self.take(")")
            return E.Call(head[1], tuple(args), _of(head, args[-1]) if args else _span(head))
        path = [head]
        while after == ".":
            self.i += 1
            path.append(self.expr_name())
            after = toks[self.i][0] if self.i < n else None
        if self.symbols:
            self.ref(path)
        last = path[-1]          # the span of _of(head, last)
        return E.Ref(tuple(p[1] for p in path),
                     _new(Span, (head[2], head[3], last[2], last[3] + len(last[1]))))

    def ref(self, names: list[Tok]) -> None:
        """The index's reading of a dotted name (symbols._Walk.ref)."""
        head = names[0][1]
        if head in self.env:
            self.occ("variable", names[0], False, self.env[head])
            rest = names[1:]
            if rest and rest[0][1] == "goal":
                rest = rest[1:]
            if rest and rest[0][1] != "spec":
                self.occ("key", rest[0])
            return
        if head == "agent" and len(names) > 1:
            self.pend("valued", names[1])
        elif head == "goal" and len(names) > 1 and names[1][1] != "spec":
            self.occ("key", names[1])
        elif len(names) == 1 and head not in CONTEXT_NAMES:
            self.pend("goal?", names[0])


_ROLE_CLAUSE = {"achieves": "goal", "requires": "capability", "needs": "attribute",
                "uses": "pmf"}


def read_symbols(chunk: str, line: int, reserved: frozenset[str]) -> Reader | None:
    """The reader after reading an organization chunk with the index's occurrences
    collected (``out``, ``pending``), or None (lark and the walk then)."""
    toks = tokens(chunk, line)
    if not toks or toks[0][0] not in ("name", "annotation") or \
            (toks[0][0] == "name" and toks[0][1] not in KEYWORDS):
        return None
    r = Reader(toks, reserved, symbols=True)
    try:
        r.result = r.statements()
    except GiveUp:
        return None
    return r


def read(chunk: str, line: int, reserved: frozenset[str]) -> list[Any] | None:
    """The statements of an organization chunk, or None (lark reads it)."""
    toks = tokens(chunk, line)
    if not toks or toks[0][0] not in ("name", "annotation") or \
            (toks[0][0] == "name" and toks[0][1] not in KEYWORDS):
        return None
    r = Reader(toks, reserved)
    try:
        return r.statements()
    except GiveUp:
        return None
