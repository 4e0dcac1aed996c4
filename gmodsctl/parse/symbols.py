"""Where every name of a model occurs: the symbol index behind hover, go to definition,
find references and rename (``gmodsctl lsp``).

Built from the same grammar as the model, so the index and the parser cannot disagree
on what a name is; downstream code sees only :class:`SymbolIndex`, never a lark tree.
"""

from __future__ import annotations

import bisect
from collections import Counter
from collections.abc import Callable, Container, Iterator, Mapping
from dataclasses import field
from itertools import accumulate, chain, repeat
from operator import itemgetter
from typing import Any, NamedTuple, TypeGuard

from lark import Token, Tree
from lark.exceptions import LarkError

from gmodsctl._dataclass import dataclass
from gmodsctl.model.lines import LineMap
from gmodsctl.model.span import Span
from gmodsctl.parse.fast import Symbols
from gmodsctl.parse.fast_org import CONTEXT_NAMES, IDENT

KINDS = ("model", "goal", "key", "event", "capability", "attribute", "characteristic",
         "table", "pmf", "role", "agenttype", "agent", "property", "variable")
"""What a name can denote. Keys are identified by name across the model: a key flows
from parent to child and along triggers by its name (Def. 5.4), so one key name is one
symbol."""

_CONTEXT_NAMES = CONTEXT_NAMES


class Occurrence(NamedTuple):
    """One name at one place (a tuple: the index makes one per name in the model, and
    a tuple is made several times faster than a frozen dataclass)."""

    kind: str
    name: str
    span: Span
    definition: bool = False
    scope: str | None = None
    """The goal a key or event belongs to; the binder of a variable (``line:col``)."""

    def contains(self, line: int, col: int) -> bool:
        """1-based line and column; the end column is exclusive but a cursor just after
        a name still counts as on it (as editors expect)."""
        s = self.span
        return s.line == line and s.col <= col <= s.end_col


class SymbolIndex:
    """Occurrences sorted by span. The by-name table and the line table are built on
    the first request that needs them (hover after an edit needs only the line table).

    An index joined from pieces (IncrementalIndex) keeps each piece as it was read and
    looks names up piece by piece, in each piece's own table, kept across versions while
    the piece's text is. A piece that moved to other lines (an edit above it added or
    removed lines) is not copied: it is read ``delta`` lines off, and what a request
    returns from it is moved to where it now stands (``occurrences`` too, on first use).
    A piece the language server's parser read is kept at its read lines (delta None,
    gmodsctl/model/lines.py): a request's line is made a read line, and what it returns
    a text line, through the version's LineMap."""

    __slots__ = ("_by_name", "_deltas", "_lines", "_lm", "_occurrences", "_pieces",
                 "_starts", "goal_parent")

    def __init__(self, occurrences: tuple[Occurrence, ...] | None = (),
                 goal_parent: tuple[tuple[str, str | None], ...] = (),
                 _lines: list[int] | None = None, _pieces: tuple[Any, ...] = (),
                 _deltas: tuple[int | None, ...] = (), _starts: list[int] | None = None,
                 _lm: LineMap | None = None) -> None:
        self._occurrences = occurrences
        self.goal_parent = goal_parent
        self._by_name: dict[tuple[str, str], list[Occurrence]] = {}
        self._lines = _lines if _lines is not None else []
        self._pieces = _pieces
        self._deltas = _deltas
        """Per piece: how many lines below where it was read it now stands."""
        self._starts = _starts if _starts is not None else []
        """Per piece: the line it now starts at (with deltas: requests find the piece)."""
        self._lm = _lm
        """The read lines of the version (pieces with delta None are at read lines)."""

    def _out(self, o: Occurrence, d: int | None) -> Occurrence:
        """A piece's occurrence where it now stands."""
        if d is None:
            return _placed(o, self._lm)
        return _at(o, d) if d else o

    @property
    def occurrences(self) -> tuple[Occurrence, ...]:
        if self._occurrences is None:
            self._occurrences = tuple(chain.from_iterable(
                p.sorted_ or () if d == 0 else [self._out(o, d) for o in p.sorted_ or ()]
                for p, d in zip(self._pieces, self._deltas, strict=True)))
        return self._occurrences

    def definition_spans(self, place: Callable[[Span], Span] | None = None
                         ) -> dict[tuple[str, str], Span]:
        """Each definition's span at text lines by (kind, name), the last one in
        occurrence order where a name is defined twice (the outline's places). Only the
        definitions are moved to text lines, not every occurrence; ``place``: how a
        span at read lines is made one at text lines (the version's LineMap's, or the
        caller's memo of it)."""
        out: dict[tuple[str, str], Span] = {}
        if self._occurrences is not None:
            for o in self._occurrences:
                if o[3]:
                    out[(o[0], o[1])] = o[2]
            return out
        for p, d in zip(self._pieces, self._deltas, strict=True):
            for o in p.sorted_ or ():
                if o[3]:
                    out[(o[0], o[1])] = o[2] if d == 0 else \
                        place(o[2]) if d is None and place is not None else self._out(o, d)[2]
        return out

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SymbolIndex) and self.occurrences == other.occurrences \
            and self.goal_parent == other.goal_parent

    __hash__ = None     # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"SymbolIndex({len(self.occurrences)} occurrences)"

    def _names(self) -> dict[tuple[str, str], list[Occurrence]]:
        if not self._by_name and self.occurrences:
            for o in self.occurrences:
                self._by_name.setdefault(self.key(o), []).append(o)
        return self._by_name

    def _named(self, key: tuple[str, str]) -> list[Occurrence]:
        if not self._pieces:
            return self._names().get(key, [])
        out: list[Occurrence] = []
        if self._deltas and key[0] == "variable":    # its scope is a place: one piece's
            name, _, scope = key[1].partition("@")
            at, _, col = scope.partition(":")
            if not at.isdigit():
                return out
            k = bisect.bisect_right(self._starts, int(at)) - 1
            if k < 0:
                return out
            d = self._deltas[k]
            was = self._lm.read_line(int(at)) if d is None and self._lm is not None else \
                int(at) - (d or 0)
            got = self._pieces[k].names().get(("variable", f"{name}@{was}:{col}"))
            return [self._out(o, d) for o in got] if got and d != 0 else list(got or ())
        for p, d in zip(self._pieces, self._deltas or repeat(0), strict=False):
            got = p.names().get(key)
            if got:
                out.extend(got if d == 0 else [self._out(o, d) for o in got])
        return out

    @staticmethod
    def key(o: Occurrence) -> tuple[str, str]:
        return (o.kind, o.name if o.kind != "variable" else f"{o.name}@{o.scope}")

    def at(self, line: int, col: int) -> Occurrence | None:
        """The first occurrence (in span order) on ``line`` that holds ``col``."""
        if self._deltas:
            k = bisect.bisect_right(self._starts, line) - 1
            if k < 0:
                return None
            p, d = self._pieces[k], self._deltas[k]
            line = self._lm.read_line(line) if d is None and self._lm is not None else \
                line - (d or 0)
            occ, lines = p.sorted_ or [], p.lines
        else:
            if not self._lines and self.occurrences:
                self._lines.extend(o.span.line for o in self.occurrences)
            occ, lines, d = self.occurrences, self._lines, 0
        for i in range(bisect.bisect_left(lines, line), len(occ)):
            o = occ[i]
            if o.span.line != line:
                break
            if o.contains(line, col):
                return self._out(o, d) if d != 0 else o
        return None

    def same(self, o: Occurrence) -> list[Occurrence]:
        """Every occurrence of the symbol ``o`` names, definitions first."""
        found = self._named(self.key(o))
        return sorted(found, key=lambda x: (not x.definition, x.span))

    def definitions(self, kind: str, name: str) -> list[Occurrence]:
        return [o for o in self._named((kind, name)) if o.definition]

    def of_kind(self, kind: str) -> Iterator[Occurrence]:
        return (o for o in self.occurrences if o.kind == kind and o.definition)

    def warm(self) -> None:
        """Build the line and name tables now (the language server, after didOpen)."""
        for _ in self.warm_steps():
            pass

    def warm_steps(self, pieces_per_step: int = 1000) -> Iterator[None]:
        """:meth:`warm` in steps of ``pieces_per_step`` pieces (2-4 ms each at 10,000
        goals): the language server runs one step at a time between the messages it
        handles, so an edit sent right after didOpen is not kept waiting for the name
        tables (the first definition or references request builds what is left). The
        collector is paused during each step (the tables are acyclic, the heap is
        large). Each piece's table depends on that piece only, so steps may run while
        later versions are made: a piece an edit replaced is simply not used again."""
        import gc

        if not self._pieces:
            was_enabled = gc.isenabled()
            gc.disable()
            try:
                if not self._lines and self.occurrences:
                    self._lines.extend(o.span.line for o in self.occurrences)
                self._names()
            finally:
                if was_enabled:
                    gc.enable()
            return
        pieces = self._pieces
        for start in range(0, len(pieces), pieces_per_step):
            was_enabled = gc.isenabled()
            gc.disable()
            try:
                for p in pieces[start:start + pieces_per_step]:
                    p.names()
            finally:
                if was_enabled:
                    gc.enable()
            yield


def _at(o: Occurrence, d: int) -> Occurrence:
    """The occurrence ``d`` lines further down (a variable's scope is its binder's
    place: it moves too)."""
    s = o[2]
    scope = o[4]
    if o[0] == "variable" and scope is not None:
        at, _, col = scope.partition(":")
        scope = f"{int(at) + d}:{col}"
    return _new(Occurrence, (o[0], o[1], _new(Span, (s[0] + d, s[1], s[2] + d, s[3])),
                             o[3], scope))


def _placed(o: Occurrence, lm: LineMap | None) -> Occurrence:
    """An occurrence read at read lines, at its text line (a variable's scope too)."""
    if lm is None:
        return o
    s = o[2]
    scope = o[4]
    if o[0] == "variable" and scope is not None:
        at, _, col = scope.partition(":")
        scope = f"{lm.line(int(at))}:{col}"
    a = lm.line(s[0])
    return _new(Occurrence, (o[0], o[1], _new(Span, (a, s[1], a if s[2] == s[0] else
                                                      lm.line(s[2]), s[3])), o[3], scope))


def _tok(t: Any) -> TypeGuard[Token]:
    return isinstance(t, Token)


def _span(t: Token) -> Span:
    return Span(t.line or 0, t.column or 0, t.end_line or 0, t.end_column or 0)


class _Walk:
    """Collects occurrences; names in expressions are classified once all declarations
    are known (a goodness may name an attribute declared further down)."""

    def __init__(self) -> None:
        self.out: list[Occurrence] = []
        self.pending: list[tuple[str, Any, str | None]] = []
        """(kind hint, NAME token, scope) of names resolved after the walk."""
        self.parents: list[tuple[str, str | None]] = []

    def add(self, kind: str, tok: Any, definition: bool = False,
            scope: str | None = None) -> None:
        self.out.append(Occurrence(kind, str(tok), _span(tok), definition, scope))

    # ---- declarations --------------------------------------------------------------
    def statement(self, t: Tree[Any]) -> None:
        kids = [c for c in t.children if c is not None]
        body = [c for c in kids if not (isinstance(c, Tree) and c.data == "annotations")]
        d = t.data
        if d == "model_decl":
            self.add("model", body[1], True)
        elif d == "goal":
            self.goal(t, None)
        elif d == "trigger":
            self.trigger(body)
        elif d == "precedes":
            for n in body:
                if _tok(n):
                    self.add("goal", n)
        elif d in ("capability_decl", "attribute_decl", "characteristic_decl"):
            kind = d.split("_")[0]
            for n in body[1:]:
                if _tok(n) and n.type == "NAME":
                    self.add(kind, n, True)
        elif d == "table_decl":
            self.add("table", body[1], True)
            for e in body[2:]:
                if isinstance(e, Tree):
                    self.strings(e)
        elif d == "pmf_decl":
            self.add("pmf", body[1], True)
            self.add("attribute", body[2], False)
            for c in body[3:]:
                if isinstance(c, Tree) and c.data == "utilizes":
                    for n in c.children:
                        if _tok(n):
                            self.add("pmf", n)
                elif isinstance(c, Tree):
                    self.expr(c, {}, None)
        elif d == "role_decl":
            self.role(body)
        elif d == "agenttype_decl":
            self.add("agenttype", body[1], True)
            for c in body[2:]:
                if isinstance(c, Tree):
                    self.agent_clause(c)
        elif d in ("agent_decl", "agents_decl"):
            self.agent(body)
        elif d in ("property_decl", "lemma_decl"):
            self.add("property", body[1], True)
            for c in body[2:]:
                if isinstance(c, Tree) and c.data == "assuming":
                    for tok in c.children:      # lemma names: references
                        if _tok(tok) and tok.type == "NAME":
                            self.add("property", tok)
                elif isinstance(c, Tree):
                    self.property_body(c)

    def goal(self, t: Tree[Any], parent: str | None) -> None:
        kids = [c for c in t.children if c is not None]
        name = next(c for c in kids if _tok(c) and c.type == "NAME")
        self.add("goal", name, True, parent)
        self.parents.append((str(name), parent))
        for c in kids:
            if not isinstance(c, Tree):
                continue
            if c.data == "params":
                for p in c.children:
                    if isinstance(p, Tree):
                        first = next(x for x in p.children if _tok(x) and x.type == "NAME")
                        self.add("key", first, True, str(name))
            elif c.data == "goal_body":
                for g in c.children:
                    if isinstance(g, Tree) and g.data == "goal":
                        self.goal(g, str(name))

    def trigger(self, body: list[Any]) -> None:
        names = [c for c in body if _tok(c) and c.type == "NAME"]
        keys = next((c for c in body if isinstance(c, Tree) and c.data == "trigger_keys"), None)
        event, source, target = names[0], names[-2], names[-1]
        self.add("event", event, True, str(source))
        if keys is not None:
            for k in keys.children:
                if _tok(k):
                    self.add("key", k, False, str(target))
        self.add("goal", source)
        self.add("goal", target)

    _ROLE_CLAUSE = {"achieves": "goal", "requires": "capability", "needs": "attribute",
                    "uses": "pmf"}

    def role(self, body: list[Any]) -> None:
        self.add("role", body[1], True)
        role = str(body[1])
        for c in body[2:]:
            if not isinstance(c, Tree):
                continue
            if c.data in self._ROLE_CLAUSE:
                for n in c.children:
                    if _tok(n):
                        self.add(self._ROLE_CLAUSE[c.data], n)
            elif c.data == "contains":
                for a in c.children:
                    if isinstance(a, Tree):
                        self.pending.append(("valued", a.children[0], None))
            elif c.data == "goodness":
                self.expr(c.children[0], {}, role)
            elif c.data == "gains":
                for g in c.children:
                    if isinstance(g, Tree):
                        self.pending.append(("valued", g.children[0], None))
                        for e in g.children[2:]:
                            if isinstance(e, Tree):
                                self.expr(e, {}, role)

    def agent_clause(self, c: Tree[Any]) -> None:
        for a in c.children:
            if isinstance(a, Tree) and a.data == "assignment":
                hint = "capability" if c.data == "possesses" else "valued"
                self.pending.append((hint, a.children[0], None))

    def agent(self, body: list[Any]) -> None:
        for c in body[1:]:
            if _tok(c) and c.type == "NAME":
                self.add("agent", c, True)
            elif isinstance(c, Tree) and c.data == "agent_type":
                self.add("agenttype", c.children[0])
            elif isinstance(c, Tree) and c.data == "agent_body":
                for clause in c.children:
                    if isinstance(clause, Tree):
                        self.agent_clause(clause)

    def property_body(self, c: Tree[Any]) -> None:
        if c.data == "robust_capability":
            names = [n for n in c.children if _tok(n) and n.type == "NAME"]
            if names:
                self.add("capability", names[-1])
        elif c.data in ("temporal", "eventually"):
            for e in c.children:
                if isinstance(e, Tree) and e.data != "fairness":
                    self.expr(e, {}, None)
        elif c.data == "leads":
            body = c.children[0]
            kids = [k for k in body.children if k is not None]
            if kids and isinstance(kids[-1], Tree) and kids[-1].data == "leads_core" and \
                    len(kids) > 1:      # forall v, ... in D: P leads to Q
                names = [k for k in kids if _tok(k) and k.type == "NAME"]
                domain = names[-1]
                if str(domain) not in _CONTEXT_NAMES:
                    self.add("goal", domain)
                inner: dict[str, str] = {}
                for v in names[:-1]:
                    inner = self.bind(v, inner, str(domain))
                for e in kids[-1].children:
                    self.expr(e, inner, None)
            else:
                for e in kids[-1].children:
                    self.expr(e, {}, None)

    # ---- expressions ---------------------------------------------------------------
    def bind(self, tok: Any, env: dict[str, str], domain: str | None) -> dict[str, str]:
        scope = f"{tok.line}:{tok.column}"
        self.add("variable", tok, True, scope)
        new = dict(env)
        new[str(tok)] = scope
        if domain is not None:
            new[f"{tok}#domain"] = domain
        return new

    def expr(self, t: Any, env: dict[str, str], role: str | None) -> None:
        if not isinstance(t, Tree):
            return
        d = t.data
        kids = [c for c in t.children if c is not None]
        if d == "string":
            self.strings(t)
        elif d == "ref":
            self.ref([k for k in kids if _tok(k)], env)
        elif d == "index":
            self.pending.append(("table", kids[0], None))
            self.expr(kids[1], env, role)
        elif d == "call":
            for a in kids[1:]:
                self.expr(a, env, role)
        elif d in ("is_", "is_not"):
            self.expr(kids[0], env, role)
        elif d == "let_expr":
            inner = env
            for b in kids[:-1]:
                if isinstance(b, Tree) and b.data == "binding":
                    self.expr(b.children[1], inner, role)
                    inner = self.bind(b.children[0], inner, None)
            self.expr(kids[-1], inner, role)
        elif d == "quant":
            names = [k for k in kids if _tok(k) and k.type == "NAME"]
            domain = names[-1]
            if str(domain) not in _CONTEXT_NAMES:
                self.add("goal", domain)
            inner = env
            for v in names[:-1]:
                inner = self.bind(v, inner, str(domain))
            self.expr(kids[-1], inner, role)
        elif d == "sum_":
            var, coll = kids[0], kids[1]
            inner = self.bind(var, env, str(coll))
            self.expr(kids[2], inner, role)
        else:
            for c in kids:
                self.expr(c, env, role)

    def strings(self, t: Tree[Any]) -> None:
        """A string that is a goal's name stands for its spec (``goal.spec == "Patrol"``,
        table keys): renaming the goal renames it."""
        for tok in t.scan_values(lambda v: _tok(v) and v.type == "STRING"):
            if len(tok) > 2 and IDENT.match(tok[1:-1]):
                inner = Token("NAME", tok[1:-1], line=tok.line, column=(tok.column or 0) + 1,
                              end_line=tok.end_line, end_column=(tok.end_column or 0) - 1)
                self.pending.append(("goal-string", inner, None))

    def ref(self, names: list[Token], env: dict[str, str]) -> None:
        head = str(names[0])
        if head in env:
            self.add("variable", names[0], False, env[head])
            rest = names[1:]
            if rest and str(rest[0]) == "goal":
                rest = rest[1:]
            if rest and str(rest[0]) != "spec":
                self.add("key", rest[0])
            return
        if head == "agent" and len(names) > 1:
            self.pending.append(("valued", names[1], None))
        elif head == "goal" and len(names) > 1 and str(names[1]) != "spec":
            self.add("key", names[1])
        elif len(names) == 1 and head not in _CONTEXT_NAMES:
            self.pending.append(("goal?", names[0], None))

    def resolve(self, declared: Mapping[str, Container[str]] | None = None) -> None:
        """Names whose kind depends on the declarations: ``agent.X`` is a capability,
        attribute or characteristic; a bare name in a property is a goal. ``declared``:
        the names defined, by kind (by default this walk's); only RESOLVING is read."""
        if declared is None:
            found: dict[str, set[str]] = {}
            for o in self.out:
                if o.definition:
                    found.setdefault(o.kind, set()).add(o.name)
            declared = found
        for hint, tok, scope in self.pending:
            name = str(tok)
            if hint == "valued":
                kind = next((k for k in ("attribute", "characteristic", "capability")
                             if name in declared.get(k, set())), "attribute")
            elif hint == "goal-string":
                if name not in declared.get("goal", set()):
                    continue
                kind = "goal"
            elif hint == "goal?":
                if name not in declared.get("goal", set()):
                    continue
                kind = "goal"
            else:
                kind = hint
            self.add(kind, tok, False, scope)


_new = tuple.__new__
"""An Occurrence from the fast reader's 5-tuple, without NamedTuple's Python-level
``_make``."""

RESOLVING = ("attribute", "characteristic", "capability", "goal")
"""The kinds whose definitions decide how pending names resolve (``_Walk.resolve``)."""


class IncrementalIndex:
    """:func:`build_index` that remembers the previous text's top-level declarations
    (``split_chunks``): after an edit only the changed declarations are read again (a
    leaf goal line edited in place is patched: gmodsctl/parse/patch.py), and the join is
    incremental too: each piece keeps its occurrences resolved and sorted, redone only
    when it is new or when the names its pending references resolve against changed.
    The result equals ``build_index``'s (tested); a piece that does not parse falls
    back to it."""

    def __init__(self, shared: bool = True) -> None:
        self._shared = shared
        """Take the symbols the language server's parser read (READ_SYMBOLS); a document
        read from disk for one request does not (they are the open document's)."""
        self._memo: dict[tuple[int, str], _Piece] = {}
        self._deltas: dict[tuple[int, str], int] = {}
        """The pieces that stand lower than where they were read, by how many lines."""
        self._read: dict[tuple[int, str], tuple[_Piece, int, frozenset[int] | None]] = {}
        """The pieces the parser read, kept at their read lines: by their first line's
        read line and text, with their last line's read line and the read lines their
        occurrences are on (None: all on the first). A piece is taken again only where
        each of those is still a read line of its lines: a version the index was not
        built for may have given an inner line another read line (the parser compares
        with its last version, the index with the last one it was built for)."""
        self._lm: LineMap | None = None
        self._placing: list[int | None] = []
        """Per piece of the last index: its delta, or None (at read lines)."""
        self._last: dict[int, _Piece] = {}
        self._declared: dict[str, dict[str, int]] = {k: {} for k in RESOLVING}
        self._ctx = object()
        self._text: str | None = None
        self._offsets: list[int] = []
        self._chunks: list[tuple[int, str]] = []
        self._pieces: list[_Piece] = []
        self._index: SymbolIndex | None = None

    @property
    def ready(self) -> bool:
        """An index was built and stands for the last text (edits update it)."""
        return self._index is not None

    def build(self, text: str, lm: LineMap | None = None) -> SymbolIndex | None:
        """A chunk in the one-declaration-per-line layout of goals, triggers and
        ``precedes`` gives its symbols straight from the fast reader
        (:func:`gmodsctl.parse.fast.read_symbols`, equal to the walk of its tree: tested);
        every other chunk is parsed by lark and walked. ``lm``: the read lines of the
        language server parser's version of ``text`` (the pieces it read are taken as
        it read them, and kept at their read lines while their text and read lines
        are)."""
        from gmodsctl.parse import fast
        from gmodsctl.parse.fast import read_symbols
        from gmodsctl.parse.gmods import bare_chunk_parser, split_chunks

        chunks = split_chunks(text)
        if chunks is None:
            self._forget()
            return build_index(text)
        import gc

        parser: Any = None
        memo: dict[tuple[int, str], _Piece] = {}
        read: dict[tuple[int, str], tuple[_Piece, int, frozenset[int] | None]] = {}
        pieces: list[_Piece] = []
        deltas: dict[tuple[int, str], int] = {}
        placing: list[int | None] = []
        used: set[int] = set()
        if not self._shared or (lm is not None and len(lm.reads) != text.count("\n") + 1):
            lm = None           # (a map of another text: the pieces are read here)
        self._lm = lm
        patched = self._patched(text, chunks)
        if patched is not None and self._index is not None and patched[2] is not None:
            return self._splice(text, chunks, patched)
        if patched is None and self._index is not None:
            replaced = self._replaced(text, chunks)
            if replaced is not None:
                return self._splice(text, chunks, replaced)
        was_enabled = gc.isenabled()
        gc.disable()     # trees and occurrences are acyclic: collections are wasted work
        by_text: dict[str, tuple[int, _Piece]] | None = None
        shifted = self._text is not None and text.count("\n") != self._text.count("\n")
        try:
            last = len(chunks) - 1
            reads = lm.reads if lm is not None else []
            n_rows = len(reads)
            was_at: dict[int, _Piece] | None = None
            last_read, same_as, symbols = self._read, fast.SAME_AS, fast.READ_SYMBOLS
            ctx = self._ctx
            for i, (line, chunk) in enumerate(chunks):
                if lm is not None:      # a piece the parser read, at its read lines
                    at = reads[line - 1]
                    stop = (chunks[i + 1][0] if i < last else n_rows + 1) - 1
                    end = reads[stop - 1]
                    key = (at, chunk)
                    hit = last_read.get(key) if last_read else None
                    if hit is not None and not _rows_kept(hit[2], reads, line - 1, stop):
                        hit = None
                    if hit is None and patched is not None and patched[0] == key:
                        hit = (patched[1], end, patched[3])   # (the same rows)
                    if hit is None and same_as and key in same_as:   # blank lines
                        origin = same_as[key]                     # added or removed in
                        was = last_read.get(origin)               # it: the piece as read
                        if was is not None and _rows_kept(was[2], reads, line - 1, stop):
                            hit = (was[0], end, was[2])
                            read[origin] = was      # (what later versions are made from)
                    if hit is not None and hit[1] == end:
                        read[key] = hit
                        pieces.append(hit[0])
                        placing.append(None)
                        continue
                    taken = symbols.pop(key, None)   # (fast.take_symbols)
                    if taken is not None:
                        if was_at is None:
                            was_at = {k[0]: p for k, (p, _, _) in last_read.items()}
                        fresh = was_at.get(at) if was_at else None   # read again as it
                        if fresh is None or taken.pending or fresh.pending or \
                                fresh.parents != taken.parents or fresh.out != taken.out:
                            out = [_new(Occurrence, o) for o in taken.out]  # was (lines
                            if taken.one_line and not taken.pending:   # added in a tree)
                                fresh = _Piece(out, taken.parents, taken.pending, None, out,
                                               ctx, [at] * len(out), None, True)  # sorted
                            else:
                                fresh = _Piece(out, taken.parents, taken.pending)
                                fresh.line_ordered = _ordered(out)
                        read[key] = (fresh, end, _occurrence_rows(fresh, at)
                                     if end != at else None)
                        pieces.append(fresh)
                        placing.append(None)
                        continue
                got = self._memo.get((line, chunk))
                if got is None and patched is not None and patched[0] == (line, chunk):
                    got = patched[1]
                if got is not None:
                    d = self._deltas.get((line, chunk))
                    if d:
                        deltas[(line, chunk)] = d
                elif i > 0 and shifted:   # the same text at another line: kept as read
                    if by_text is None:
                        by_text = {c: (ln, p) for (ln, c), p in self._memo.items() if ln > 1}
                    hit_t = by_text.get(chunk)
                    if hit_t is not None:
                        got = hit_t[1]
                        if id(got) in used:     # the same text twice: two pieces
                            got = got.twin()
                        d = line - hit_t[0] + self._deltas.get((hit_t[0], chunk), 0)
                        if d:
                            deltas[(line, chunk)] = d
                if got is None:
                    sym = read_symbols(chunk, line, i == 0)
                    if sym is not None:
                        got = _Piece([_new(Occurrence, o) for o in sym.out], sym.parents,
                                     sym.pending)
                        got.line_ordered = _ordered(got.out)
                    else:
                        if parser is None:
                            parser = bare_chunk_parser()
                        tree = parser.parse("\n" * (line - 1) + chunk,
                                            start="start" if i == 0 else "statements")
                        got = _walked([st for st in tree.children if isinstance(st, Tree)])
                        if got is None:
                            self._forget()
                            return None
                memo[(line, chunk)] = got
                pieces.append(got)
                placing.append(deltas.get((line, chunk), 0))
                used.add(id(got))
            self._memo = memo
            self._read = read
            self._deltas = deltas
            self._placing = placing
            self._remember(text, chunks)
            self._pieces = pieces
            self._index = self._join(pieces, placing if deltas or read else None,
                                     [ln for ln, _ in chunks], lm)
            return self._index
        except LarkError:
            self._forget()
            return build_index(text)
        finally:
            if was_enabled:
                gc.enable()

    def _forget(self) -> None:
        self._memo, self._last, self._text, self._index = {}, {}, None, None
        self._deltas = {}
        self._read = {}
        self._placing = []
        self._pieces = []
        self._declared = {k: {} for k in RESOLVING}
        self._ctx = object()

    def _remember(self, text: str, chunks: list[tuple[int, str]]) -> None:
        offsets = [0, *accumulate(len(c) for _, c in chunks)]
        offsets.pop()
        self._text, self._chunks, self._offsets = text, chunks, offsets

    def _patched(self, text: str, chunks: list[tuple[int, str]]
                 ) -> tuple[tuple[int, str], _Piece, int | None, frozenset[int] | None
                            ] | None:
        """The piece of a leaf goal line edited in place: the old piece with that line's
        occurrences read again (the goal keeps its name and parent, so its scope and the
        parents are the old ones)."""
        from gmodsctl.parse import patch
        from gmodsctl.parse.fast import read_symbols

        if self._text is None:
            return None
        edit = patch.line_edit(self._text, text, self._offsets)
        if edit is None or edit.piece >= len(chunks):
            return None
        line_k, old_chunk = self._chunks[edit.piece]
        new_line, new_chunk = chunks[edit.piece]
        lm = self._lm
        if edit.piece < len(self._placing) and self._placing[edit.piece] is None:
            if lm is None:      # a piece at read lines: patched there
                return None
            at_k = lm.read_line(line_k)
            hit = self._read.get((at_k, old_chunk))
            stop = chunks[edit.piece + 1][0] - 1 if edit.piece + 1 < len(chunks) else \
                len(lm.reads)
            if hit is not None and not _rows_kept(hit[2], lm.reads, new_line - 1, stop):
                hit = None          # (read lines changed under it: read again)
            old = hit[0] if hit is not None else None
            rows = hit[2] if hit is not None else None
            line, key = lm.read_line(edit.line), (at_k, new_chunk)
        else:
            rows = None
            old = self._memo.get((line_k, old_chunk))
            if old is not None and self._deltas.get((line_k, old_chunk)):
                return None         # a piece read elsewhere: read again (not patched)
            line, key = edit.line, (new_line, new_chunk)
        at = edit.start - self._offsets[edit.piece]
        if old is None or new_line != line_k or \
                new_chunk != old_chunk[:at] + edit.new + old_chunk[at + len(edit.old):]:
            return None
        if any(tok_line(t) == line for _, t, _ in old.pending):
            return None
        sym = read_symbols(edit.new, line, False)
        if sym is None or sym.pending or len(sym.parents) != 1:
            return None
        if old.line_ordered:
            lo = bisect.bisect_left(old.out, line, key=_line_of)
            hi = bisect.bisect_right(old.out, line, key=_line_of)
            where = list(range(lo, hi))
        else:
            where = [i for i, o in enumerate(old.out) if o.span.line == line]
        heads = [old.out[i] for i in where if old.out[i].kind == "goal" and
                 old.out[i].definition]
        if not where or len(heads) != 1 or where[-1] - where[0] + 1 != len(where):
            return None
        scope = heads[0].scope
        fresh = [Occurrence._make(o) for o in sym.out]
        fresh = [Occurrence(o.kind, o.name, o.span, o.definition, scope)
                 if o.kind == "goal" and o.definition else o for o in fresh]
        out = old.out[:where[0]] + fresh + old.out[where[-1] + 1:]
        piece = _Piece(out, old.parents, old.pending, old.defs)   # the same goal defined
        piece.line_ordered = old.line_ordered
        derived = False
        if old.sorted_ is not None and old.ctx is self._ctx:
            # the line's resolved occurrences are its own (no pending name on it): the
            # old sorted list with that line's run replaced is the new one
            lo = bisect.bisect_left(old.lines, line)
            hi = bisect.bisect_right(old.lines, line)
            mine = sorted(fresh, key=_span_key)
            piece.sorted_ = old.sorted_[:lo] + mine + old.sorted_[hi:]
            piece.lines = old.lines[:lo] + [line] * len(mine) + old.lines[hi:]
            piece.ctx = old.ctx
            if old.by_name is not None:
                table = dict(old.by_name)
                for o in old.sorted_[lo:hi]:
                    k = SymbolIndex.key(o)
                    table[k] = [x for x in table[k] if x is not o]
                    if not table[k]:
                        del table[k]
                for o in mine:
                    k = SymbolIndex.key(o)
                    table[k] = [*table.get(k, ()), o]
                    table[k].sort(key=_span_key)
                piece.by_name = table
            derived = True
        return key, piece, edit.piece if derived else None, rows

    def _replaced(self, text: str, chunks: list[tuple[int, str]]
                  ) -> tuple[tuple[int, str], _Piece, int | None, frozenset[int] | None
                             ] | None:
        """A one-line piece at read lines (a role, a trigger, a capability line) whose
        line was edited in place and which defines what it did: its new piece, resolved
        alone - the names it resolves against are unchanged, so every other piece's
        resolution is too - to be spliced in. None for any other edit (then the
        ordinary way: every piece looked up)."""
        from gmodsctl.parse import fast
        from gmodsctl.parse.cut import _common_prefix, _common_suffix
        from gmodsctl.parse.fast import read_symbols

        old_text, lm = self._text, self._lm
        if old_text is None or lm is None or len(chunks) != len(self._chunks) or \
                old_text == text:
            return None
        p = _common_prefix(old_text, text)
        sfx = _common_suffix(old_text, text, min(len(old_text), len(text)) - p)
        if "\n" in old_text[p:len(old_text) - sfx] or "\n" in text[p:len(text) - sfx]:
            return None                   # more than one line changed
        k = bisect.bisect_right(self._offsets, p) - 1
        if k <= 0 or k >= len(self._placing) or self._placing[k] is not None:
            return None
        (line, old_chunk), (new_line, new_chunk) = self._chunks[k], chunks[k]
        if new_line != line or old_chunk.count("\n") > 1 or new_chunk.count("\n") > 1 or \
                [ln for ln, _ in chunks] != [ln for ln, _ in self._chunks]:
            return None                   # (the cut moved: every piece is looked up)
        at = lm.read_line(line)
        hit = self._read.get((at, old_chunk))
        if hit is None or hit[2] is not None:     # (its occurrences all on its line)
            return None
        old = hit[0]
        sym = fast.READ_SYMBOLS.pop((at, new_chunk), None)
        if sym is None:
            sym = read_symbols(new_chunk, at, False)
        if sym is None or sym.parents:
            return None                   # (goal lines are _patched's)
        out = [_new(Occurrence, o) for o in sym.out]
        piece = _Piece(out, sym.parents, sym.pending)
        if self._defs(piece) != self._defs(old):
            return None                   # it defines something else: names change
        if sym.pending:
            walk = _Walk()
            walk.out = list(out)
            walk.pending = sym.pending
            walk.resolve(self._declared)
            walk.out.sort(key=_span_key)
            done = walk.out
        else:
            done = sorted(out, key=_span_key)
        piece.sorted_, piece.ctx = done, self._ctx
        piece.lines = [o.span.line for o in done]
        piece.line_ordered = _ordered(out)
        return (at, new_chunk), piece, k, None

    def _splice(self, text: str, chunks: list[tuple[int, str]],
                patched: tuple[tuple[int, str], _Piece, int | None, frozenset[int] | None]
                ) -> SymbolIndex:
        """The last index with one piece's run of occurrences replaced by the patched
        piece's (the cut and every other piece unchanged: only that piece's text, and
        the offsets after it, moved)."""
        key, piece, k, _ = patched
        assert k is not None and self._index is not None
        old = self._pieces[k]
        start = sum(len(p.sorted_ or ()) for p in self._pieces[:k])
        stop = start + len(old.sorted_ or ())
        ix = self._index
        if self._placing[k] is None:        # at read lines (the same ones)
            self._read = dict(self._read)
            old_key = (key[0], self._chunks[k][1])
            _, end, rows = self._read.pop(old_key)
            self._read[key] = (piece, end, rows)    # (a line edited in place: its rows)
        else:
            self._memo = dict(self._memo)
            del self._memo[self._chunks[k]]
            self._memo[key] = piece
        self._pieces = [*self._pieces[:k], piece, *self._pieces[k + 1:]]
        del self._last[id(old)]
        self._last[id(piece)] = piece
        delta = len(text) - len(self._text or "")
        self._text, self._chunks = text, chunks
        self._offsets = self._offsets[:k + 1] + [o + delta for o in self._offsets[k + 1:]]
        if ix._deltas:          # pieces read at other lines: the index is piece by piece
            self._index = SymbolIndex(None, ix.goal_parent, _pieces=tuple(self._pieces),
                                      _deltas=ix._deltas, _starts=ix._starts, _lm=ix._lm)
            return self._index
        occ = ix.occurrences
        lines = ix._lines if ix._lines else [o.span.line for o in occ]
        self._index = SymbolIndex((*occ[:start], *(piece.sorted_ or ()), *occ[stop:]),
                                  ix.goal_parent,
                                  _lines=[*lines[:start], *piece.lines, *lines[stop:]],
                                  _pieces=tuple(self._pieces))
        return self._index

    def _join(self, pieces: list[_Piece], deltas: list[int | None] | None = None,
              starts: list[int] | None = None, lm: LineMap | None = None) -> SymbolIndex:
        """The pieces' occurrences, each piece resolved and sorted on its own: pieces
        hold disjoint line ranges in order, so the concatenation is the whole sort."""
        now = {id(p): p for p in pieces}
        gone = [p for i, p in self._last.items() if i not in now]
        came = [p for i, p in now.items() if i not in self._last]
        same_defs = {id(p.defs) for p in gone if p.defs is not None} & \
            {id(p.defs) for p in came if p.defs is not None}   # a patched piece's
        before: dict[tuple[str, str], bool] = {}
        plus: Counter[tuple[str, str]] = Counter()
        minus: Counter[tuple[str, str]] = Counter()
        defs = self._defs
        plus.update(chain.from_iterable(   # (one counting pass: 9,000 pieces at 10,000 goals)
            defs(p) for p in came if p.defs is None or id(p.defs) not in same_defs))
        minus.update(chain.from_iterable(  # a piece read again defines mostly what it did:
            defs(p) for p in gone          # only the difference is counted
            if p.defs is None or id(p.defs) not in same_defs))
        same = dict.__eq__(plus, minus)     # (Counter's == is a Python loop)
        for (kind, name) in (plus.keys() | minus.keys()) if not same else ():
            sign = plus[(kind, name)] - minus[(kind, name)]
            if sign:
                names = self._declared[kind]
                count = names.get(name, 0)
                before[(kind, name)] = count > 0
                if count + sign:
                    names[name] = count + sign
                else:
                    del names[name]
        if any((name in self._declared[kind]) != was for (kind, name), was in before.items()):
            self._ctx = object()
        self._last = now
        for p in pieces:
            if p.sorted_ is None or (p.pending and p.ctx is not self._ctx):
                if p.pending:
                    walk = _Walk()
                    walk.out = list(p.out)
                    walk.pending = p.pending
                    walk.resolve(self._declared)
                    walk.out.sort(key=_span_key)
                    done = walk.out
                else:               # nothing to resolve: its own occurrences, sorted
                    done = sorted(p.out, key=_span_key)
                p.sorted_, p.ctx, p.by_name = done, self._ctx, None
                p.lines = [o.span.line for o in done]
        parents = tuple(chain.from_iterable(p.parents for p in pieces))
        if deltas is not None:      # pieces read at other lines: looked up piece by piece
            return SymbolIndex(None, parents, _pieces=tuple(pieces), _deltas=tuple(deltas),
                               _starts=starts, _lm=lm)
        return SymbolIndex(tuple(chain.from_iterable(p.sorted_ or () for p in pieces)),
                           parents, _lines=list(chain.from_iterable(p.lines for p in pieces)),
                           _pieces=tuple(pieces))

    def _defs(self, p: _Piece) -> list[tuple[str, str]]:
        """The piece's definitions of the resolving kinds (kept on the piece)."""
        if p.defs is None:
            declared = self._declared           # (by index: a tuple's fields are
            p.defs = [(o[0], o[1]) for o in p.out if o[3] and o[0] in declared]   # slow)
        return p.defs


@dataclass(eq=False, slots=True)
class _Piece:
    """One top-level declaration's walk, kept across versions: its occurrences, goal
    parents, and the names resolved once every declaration is known; then, per version
    of the names it resolves against, its occurrences resolved and sorted."""

    out: list[Occurrence]
    parents: list[tuple[str, str | None]]
    pending: list[tuple[str, Any, str | None]]
    defs: list[tuple[str, str]] | None = None
    sorted_: list[Occurrence] | None = None
    ctx: object | None = None
    lines: list[int] = field(default_factory=list)
    by_name: dict[tuple[str, str], list[Occurrence]] | None = None
    line_ordered: bool = False
    """Its occurrences are in line order as read (the line reader's are)."""

    def twin(self) -> _Piece:
        """Another piece of the same text (a version counts each piece's definitions
        once: the same text at two places is two pieces)."""
        new = _Piece(self.out, self.parents, self.pending, None, self.sorted_, self.ctx,
                     self.lines, self.by_name, self.line_ordered)
        return new

    def names(self) -> dict[tuple[str, str], list[Occurrence]]:
        """The resolved occurrences by symbol (SymbolIndex.key), built on first use."""
        if self.by_name is None:
            table: dict[tuple[str, str], list[Occurrence]] = {}
            get = table.get
            for o in self.sorted_ or ():
                kind = o[0]
                k = (kind, o[1]) if kind != "variable" else (kind, f"{o[1]}@{o[4]}")
                got = get(k)
                if got is None:
                    table[k] = [o]
                else:
                    got.append(o)
            self.by_name = table
        return self.by_name


def _occurrence_rows(p: _Piece, first: int) -> frozenset[int] | None:
    """The read lines a piece's occurrences and pending names are on (None: every one
    on its first)."""
    rows = {o[2][0] for o in p.out}
    rows.update([o[2][2] for o in p.out if o[2][2] != o[2][0]])
    rows.update([tok_line(t) for _, t, _ in p.pending])
    return None if rows <= {first} else frozenset(rows)


def _rows_kept(rows: frozenset[int] | None, reads: list[int], a: int, b: int) -> bool:
    """Each of ``rows`` is still the read line of one of the piece's lines
    (``reads[a:b]``)."""
    return rows is None or rows.issubset(reads[a:b])


def _line_of(o: Occurrence) -> int:
    return o.span.line


def _ordered(out: list[Occurrence]) -> bool:
    lines = [o[2][0] for o in out]
    return lines == sorted(lines)       # (C comparisons: a tree's piece has 30,000)


def tok_line(tok: Any) -> int:
    """The line of a pending name (a lark token or the fast reader's)."""
    line = getattr(tok, "line", None)
    if isinstance(line, int):
        return line
    span = getattr(tok, "span", None)
    return span.line if span is not None else 0


def _walked(statements: list[Tree[Any]]) -> _Piece | None:
    walk = _Walk()
    try:
        for st in statements:
            walk.statement(st)
    except RecursionError:
        return None
    return _Piece(walk.out, walk.parents, walk.pending)


def _index_of_walked(pieces: list[_Piece]) -> SymbolIndex:
    """The pieces' walks joined, resolved and sorted: what one walk of the whole text
    gives (the walk adds, per declaration, in order; resolution reads every one)."""
    walk = _Walk()
    for piece in pieces:
        walk.out.extend(piece.out)
        walk.parents.extend(piece.parents)
        walk.pending.extend(piece.pending)
    walk.resolve()
    walk.out.sort(key=_span_key)
    return SymbolIndex(tuple(walk.out), tuple(walk.parents))


_span_key: Callable[[Occurrence], Span] = itemgetter(2)
"""An occurrence's place (a span is a tuple: line, column, end line, end column)."""


def build_index(text: str) -> SymbolIndex | None:
    """The symbol index of ``.gmods`` text, or None when it does not parse."""
    from gmodsctl.parse.gmods import bare_parser

    try:
        tree = bare_parser().parse(text)
    except LarkError:
        return None
    return _index_of([st for st in tree.children if isinstance(st, Tree)])


def _index_of(statements: list[Tree[Any]]) -> SymbolIndex | None:
    return _index_of_pieces([statements])


def _index_of_pieces(pieces: list[list[Tree[Any]] | Symbols]) -> SymbolIndex | None:
    """The walk of each piece's trees, or its symbols as the fast reader gave them."""
    walk = _Walk()
    try:
        for piece in pieces:
            if isinstance(piece, Symbols):
                walk.out.extend(map(Occurrence._make, piece.out))
                walk.parents.extend(piece.parents)
                continue
            for st in piece:
                walk.statement(st)
    except RecursionError:  # nesting beyond what parse_model accepts: no index
        return None
    walk.resolve()
    walk.out.sort(key=_span_key)
    return SymbolIndex(tuple(walk.out), tuple(walk.parents))
