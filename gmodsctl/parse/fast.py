"""A hand-written reader for the declarations that make up most of a large model: goal trees
whose keys are plain or typed names, triggers and ``precedes`` (issue 24: lark's LALR
parse was most of the time of ``check`` and of the language server at 10,000 goals).

It builds exactly what the grammar's callbacks in :mod:`gmodsctl.parse.gmods` build for
the same text - the same objects with the same spans - or gives up (None) at the first
thing outside that subset (an annotation, a string, a number, a block comment, a keyword
where a name stands, a syntax error), and the chunk goes to lark. So it can only be
faster, never different; ``tests/parse/test_fast.py`` compares the two, spans included,
on every shipped model, generated models and random goal trees.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import cache
from sys import intern as _intern
from typing import Any

from gmodsctl import _regex
from gmodsctl._dataclass import maker
from gmodsctl.model.span import NO_SPAN, Span
from gmodsctl.model.spec import Param, Precedes, Trigger
from gmodsctl.model.types import PARAM_TYPES
from gmodsctl.parse import fast_org
from gmodsctl.parse.nodes import GoalNode

_new = tuple.__new__
"""``_new(Span, (a, b, c, d))``: a span without the named tuple's ``__new__`` (half the
cost; 90,000 spans at 10,000 goals)."""
_param = maker(Param)
_new_trigger = maker(Trigger)
"""Every field positionally, the slots set directly (gmodsctl/_dataclass.py: 18,000
parameters and 8,000 triggers per 10,000 goals)."""

_TOKEN = _regex.compile(r"(//[^\n]*)|([A-Za-z_][A-Za-z0-9_]*)|(->|-x)|([(){},:])|(\S)")
"""Per line: a comment, a name, an arrow, punctuation, or anything else (give up)."""
_ODD_SPACE = _regex.compile(r"[^\S \t\r\f\n]")
"""Whitespace the grammar does not skip (a vertical tab, Unicode spaces)."""
_QUOTED_WORD = _regex.compile(r'"([A-Za-z_][A-Za-z0-9_]*)"')
"""A word the grammar spells (its quoted literals)."""


@cache
def _reserved() -> frozenset[str]:
    """Every word the grammar spells (a name equal to one is left to lark)."""
    from gmodsctl.parse.grammars import grammar_text

    return frozenset(_QUOTED_WORD.findall(grammar_text("gmods.lark")))


class _GiveUp(Exception):
    pass


Tok = tuple[str, str, int, int]
"""(kind, text, line, column): one token (kind ``name``, ``arrow`` or the punctuation
itself); columns count from 1, as lark's do."""


def _tokens(text: str, line: int) -> list[Tok] | None:
    if _ODD_SPACE.search(text) is not None:
        return None
    out: list[Tok] = []
    add = out.append
    for n, row in enumerate(text.split("\n"), line):
        for m in _TOKEN.finditer(row):
            comment, name, arrow, punct, other = m.groups()
            if name is not None:
                add(("name", name, n, m.start() + 1))
            elif punct is not None:
                add((punct, punct, n, m.start() + 1))
            elif arrow is not None:
                add(("arrow", arrow, n, m.start() + 1))
            elif other is not None:
                return None
    return out


def _span(t: Tok) -> Span:
    return _new(Span, (t[2], t[3], t[2], t[3] + len(t[1])))


def _between(a: Tok, b: Tok) -> Span:
    return _new(Span, (a[2], a[3], b[2], b[3] + len(b[1])))


class _Reader:
    def __init__(self, toks: list[Tok], node: Any) -> None:
        self.toks = toks
        self.i = 0
        self.reserved = _reserved()
        self.node = node
        """The goal node class (gmodsctl.parse.nodes.GoalNode)."""

    def peek(self) -> Tok | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, kind: str) -> Tok:
        t = self.peek()
        if t is None or t[0] != kind:
            raise _GiveUp
        self.i += 1
        return t

    def word(self, text: str) -> Tok:
        t = self.take("name")
        if t[1] != text:
            raise _GiveUp
        return t

    def name(self) -> Tok:
        t = self.take("name")
        if t[1] in self.reserved:
            raise _GiveUp
        return t

    def at(self, kind: str, text: str | None = None) -> bool:
        t = self.peek()
        return t is not None and t[0] == kind and (text is None or t[1] == text)

    # ---- the subset -------------------------------------------------------------------
    def statements(self) -> list[Any]:
        out: list[Any] = []
        while self.peek() is not None:
            if self.at("name", "goal"):
                out.append(self.goal())
            elif self.at("name", "trigger"):
                out.append(self.trigger())
            else:
                out.append(self.precedes())
        return out

    def goal(self) -> Any:
        # an explicit stack: trees are deep and wide (GoalNodes are built when closed)
        kw = self.word("goal")
        root = self._goal_head(kw)
        stack = [root]
        while stack:
            node = stack[-1]
            if node[4] is None:                # no body: done
                stack.pop()
                self._close(stack, node)
                continue
            if self.at("name", "goal"):
                stack.append(self._goal_head(self.word("goal")))
                continue
            rb = self.take("}")
            node[5] = rb
            stack.pop()
            self._close(stack, node)
        return root[6]

    def _goal_head(self, kw: Tok) -> list[Any]:
        """[kw, name, params, decomposition, '{' or None, '}', node, children]."""
        name = self.name()
        params: tuple[Param, ...] = ()
        if self.at("("):
            params = self.params()
        decomp = None
        if self.at("name", "and") or self.at("name", "or"):
            decomp = self.take("name")[1]
        lb = self.take("{") if self.at("{") else None
        return [kw, name, params, decomp, lb, None, None, []]

    def _close(self, stack: list[list[Any]], node: list[Any]) -> None:
        kw, name, params, decomp, lb, rb, _, kids = node
        built = self.node(name[1], params, decomp, kids, _between(kw, name),
                          _between(lb, rb) if lb is not None else NO_SPAN, ())
        node[6] = built
        if stack:
            stack[-1][7].append(built)

    def params(self) -> tuple[Param, ...]:
        self.take("(")
        out = [self.param()]
        while self.at(","):
            self.take(",")
            out.append(self.param())
        self.take(")")
        return tuple(out)

    def param(self) -> Param:
        name = self.name()
        if self.at(":"):
            self.take(":")
            ty = self.name()
            if ty[1] not in PARAM_TYPES or self.at("name", "in"):
                raise _GiveUp            # an error, or a range: lark says it
            return Param(name[1], None, _between(name, ty), (), ty[1], None)
        if self.at("name", "in"):
            raise _GiveUp                # a finite domain: strings, left to lark
        return Param(name[1], None, _span(name), (), "string", None)

    def trigger(self) -> Trigger:
        kw = self.word("trigger")
        event = self.name()
        keys: list[Tok] = []
        if self.at("("):
            self.take("(")
            if not self.at(")"):
                keys.append(self.name())
                while self.at(","):
                    self.take(",")
                    keys.append(self.name())
            self.take(")")
        self.take(":")
        source = self.name()
        arrow = self.take("arrow")
        target = self.name()
        return Trigger(event[1], tuple(k[1] for k in keys), source[1], target[1],
                       arrow[1] == "->", _between(kw, target), _span(source), _span(target),
                       (), _span(event), tuple(_span(k) for k in keys))

    def precedes(self) -> list[Precedes]:
        before = self.name()
        self.word("precedes")
        after = [self.name()]
        while self.at(","):
            self.take(",")
            after.append(self.name())
        return [Precedes(before[1], a[1], _between(before, a), _span(a)) for a in after]


_W = r"[ \t\f\r]*"
_N = r"([A-Za-z_][A-Za-z0-9_]*)"
_END = _W + r"(?://[^\n]*)?"
_GOAL_LINE = _regex.compile(_W + r"(goal)[ \t\f\r]+" + _N + _W + r"(?:(\()([^()\n]*)\))?" + _W +
                        r"(?:(and|or)(?![A-Za-z0-9_]))?" + _W + r"(\{)?" + _END)
_CLOSE_LINE = _regex.compile(_W + r"(\})" + _END)
_TRIGGER_LINE = _regex.compile(_W + r"(trigger)[ \t\f\r]+" + _N + _W +
                           r"(?:(\()([^()\n]*)\))?" + _W + ":" + _W + _N + _W +
                           r"(->|-x)" + _W + _N + _END)
_PRECEDES_LINE = _regex.compile(_W + _N + r"[ \t\f\r]+precedes[ \t\f\r]+(" + _N[1:-1] +
                            r"(?:" + _W + "," + _W + _N[1:-1] + r")*)" + _END)
_MODEL_LINE = _regex.compile(_W + r"(model)[ \t\f\r]+" + _N + _END)
_BLANK_LINE = _regex.compile(_END)
_PIECE = _regex.compile(_W + _N + _W + r"(?::" + _W + _N + _W + r")?")
_NAMES = _regex.compile(_N)
_FIRST_WORD = _regex.compile(r"\s*(?://[^\n]*\n\s*)*(?:@[A-Za-z_][A-Za-z0-9_]*\s*\(\s*\"[^\"\\\n]*\"\s*\)"
                         r"\s*(?://[^\n]*\n\s*)*)*" + _N)


Symbol = tuple[str, str, Span, bool, str | None]
"""(kind, name, span, definition, scope): an occurrence for the symbol index, as
:class:`gmodsctl.parse.symbols._Walk` records it from a parse tree."""


class Symbols:
    """The occurrences and the goal-parent pairs of a chunk, in the walk's order."""

    def __init__(self) -> None:
        self.out: list[Symbol] = []
        self.parents: list[tuple[str, str | None]] = []
        self.pending: list[tuple[str, Any, str | None]] = []
        """Names the walk resolves once every declaration is known (kind hint, name
        with its place, scope)."""
        self.one_line = False
        """Every occurrence is on one line, in span order (a trigger line's)."""


FAILED: list[tuple[int, list[int]] | None] = [None]
"""Where the line reader last gave up inside a piece: the read line of that line and
the read lines of the goals still open there (gmodsctl/parse/gmods.py finds the piece's
syntax error from them, with lark over those lines alone)."""


def _failed(n: int, stack: list[list[Any]]) -> list[Any] | None:
    """None, the line reader's answer, with where it gave up (``FAILED``)."""
    FAILED[0] = (n, [e[0][0] for e in stack])
    return None


def _lines(chunk: str, line: int, first: bool, node: Any, sym: Symbols | None = None,
           record: bool = True, rows: Sequence[int] | None = None) -> list[Any] | None:
    """The common layout, a declaration per line (what ``gmodsctl fmt`` and the
    generators write), read with one match per line; None for anything else. ``sym``
    collects the chunk's symbols on the way, and then the goal lines read go into
    :data:`GOAL_LINES` unless ``record`` is off: the index reading one edited piece
    again must not stand for the parser's last version (:func:`next_version` would
    take its few lines for all the tree's, and the next edit in the tree would read
    every line afresh, every leaf's spec goal new to the checks: 0.6 s at 10,000 goals)."""
    reserved = _reserved()
    recorded = GOAL_LINES[1] if record else None
    out: list[Any] = []
    stack: list[list[Any]] = []      # open goals: [span, name, params, decomp, '{', kids]
    expect_model = first
    for n, row in (enumerate(chunk.split("\n"), line) if rows is None else
                   zip(rows, chunk.split("\n"), strict=False)):  # each at its read line
        if expect_model:
            if _BLANK_LINE.fullmatch(row):
                continue
            m = _MODEL_LINE.fullmatch(row)
            if m is None or m.group(2) in reserved:
                return _failed(n, stack)
            out.append(("model", m.group(2), Span(n, m.start(1) + 1, n, m.end(2) + 1), ()))
            if sym is not None:
                sym.out.append(("model", m.group(2), Span(n, m.start(2) + 1, n, m.end(2) + 1),
                                True, None))
            expect_model = False
            continue
        if sym is not None:
            hit = GOAL_LINES[0].get((n, row))     # (only goal lines are recorded)
            if hit is not None:    # the line as the previous version read it, at this line
                if recorded is not None:
                    recorded[(n, row)] = hit
                parent = stack[-1][1] if stack else None
                sym.out.append(("goal", hit[0], hit[3], True, parent))
                sym.parents.append((hit[0], parent))
                sym.out.extend(hit[4])
                if hit[6] is not None:     # (name, params, head, name span, keys, and/or,
                    stack.append([hit[2], hit[0], hit[1], hit[5], hit[6], []])  # '{', leaf)
                else:
                    (stack[-1][5] if stack else out).append(hit[7])
                continue
        m = _GOAL_LINE.fullmatch(row)
        if m is not None:
            name = _intern(m.group(2))
            if name in reserved:
                return _failed(n, stack)
            params: tuple[Param, ...] = ()
            names: list[Span] = []
            if m.group(3) is not None:
                got = _params(m.group(4), n, m.start(4), reserved, names)
                if got is None:
                    return _failed(n, stack)
                params = got
            head = _new(Span, (n, m.start(1) + 1, n, m.end(2) + 1))
            lb = _new(Span, (n, m.start(6) + 1, n, m.end(6) + 1)) if m.group(6) is not None \
                else None
            leaf = node(name, params, m.group(5), [], head, NO_SPAN, ()) if lb is None \
                else None
            if sym is not None:
                parent = stack[-1][1] if stack else None
                nspan = _new(Span, (n, m.start(2) + 1, n, m.end(2) + 1))
                keys = tuple(("key", p.name, sp, True, name)
                             for p, sp in zip(params, names, strict=True))
                sym.out.append(("goal", name, nspan, True, parent))
                sym.parents.append((name, parent))
                sym.out.extend(keys)
                if recorded is not None:
                    recorded[(n, row)] = (name, params, head, nspan, keys, m.group(5), lb,
                                          leaf)
            if lb is not None:
                stack.append([head, name, params, m.group(5), lb, []])
            else:
                (stack[-1][5] if stack else out).append(leaf)
            continue
        if _BLANK_LINE.fullmatch(row):   # (after the goal line: no goal line is blank)
            continue
        m = _CLOSE_LINE.fullmatch(row)
        if m is not None:
            if not stack:
                return _failed(n, stack)
            head, name, params, decomp, lb, kids = stack.pop()
            body = _new(Span, (lb.line, lb.col, n, m.end(1) + 1))
            built = node(name, params, decomp, kids, head, body, ())
            (stack[-1][5] if stack else out).append(built)
            continue
        if stack:
            return _failed(n, stack)                  # only goals inside a goal's body
        m = _TRIGGER_LINE.fullmatch(row)
        if m is not None:
            trig = _trigger(m, n, reserved)
            if trig is None:
                return _failed(n, stack)
            out.append(trig)
            if sym is not None:
                sym.out.append(("event", trig.event, trig.event_span, True, trig.source))
                sym.out.extend(("key", k, sp, False, trig.target)
                               for k, sp in zip(trig.keys, trig.key_spans, strict=True))
                sym.out.append(("goal", trig.source, trig.source_span, False, None))
                sym.out.append(("goal", trig.target, trig.target_span, False, None))
            continue
        m = _PRECEDES_LINE.fullmatch(row)
        if m is not None:
            before = m.group(1)
            after = [(a.group(1), a.start() + m.start(2)) for a in _NAMES.finditer(m.group(2))]
            if before in reserved or reserved.intersection(a for a, _ in after):
                return _failed(n, stack)
            out.append([Precedes(before, a, _new(Span, (n, m.start(1) + 1, n, c + len(a) + 1)),
                                 _new(Span, (n, c + 1, n, c + len(a) + 1))) for a, c in after])
            if sym is not None:
                sym.out.append(("goal", before, _new(Span, (n, m.start(1) + 1, n, m.end(1) + 1)),
                                False, None))
                sym.out.extend(("goal", a, _new(Span, (n, c + 1, n, c + len(a) + 1)), False, None)
                               for a, c in after)
            continue
        return _failed(n, stack)
    if stack or expect_model:
        return None
    return out


_KEYS = _regex.compile(_W + "(?:" + _N[1:-1] + "(?:" + _W + "," + _W + _N[1:-1] + ")*" + _W + ")?")


def _trigger(m: re.Match[str], n: int, reserved: frozenset[str]) -> Trigger | None:
    """A trigger line's Trigger (the grammar's ``trigger`` callback, spans included)."""
    event, source, arrow, target = m.group(2, 5, 6, 7)
    if event in reserved or source in reserved or target in reserved:
        return None
    source, target = _intern(source), _intern(target)
    keys: tuple[str, ...] = ()
    key_spans: tuple[Span, ...] = ()
    if m.group(3) is not None:
        inner = m.group(4)
        base = m.start(4) + 1
        if inner.isidentifier() and inner.isascii():   # one key, no spaces: _KEYS's
            key = _intern(inner)                       # match without the regex
            if key in reserved:
                return None
            keys, key_spans = (key,), (_new(Span, (n, base, n, base + len(key))),)
        elif _KEYS.fullmatch(inner) is None:
            return None
        else:
            names: list[str] = []
            spans: list[Span] = []
            for k in _NAMES.finditer(inner):   # (a loop: generators cost more than a key)
                key = _intern(k.group(1))
                if key in reserved:
                    return None
                names.append(key)
                a, b = k.span()
                spans.append(_new(Span, (n, base + a, n, base + b)))
            keys, key_spans = tuple(names), tuple(spans)
    s1 = m.start(1)
    s2, e2 = m.span(2)
    s5, e5 = m.span(5)
    s7, e7 = m.span(7)
    return _new_trigger(event, keys, source, target, arrow == "->",
                        _new(Span, (n, s1 + 1, n, e7 + 1)), _new(Span, (n, s5 + 1, n, e5 + 1)),
                        _new(Span, (n, s7 + 1, n, e7 + 1)), (),
                        _new(Span, (n, s2 + 1, n, e2 + 1)), key_spans)


def _params(text: str, n: int, base: int, reserved: frozenset[str], names: list[Span]
            ) -> tuple[Param, ...] | None:
    """The params; ``names`` gets each key's name span."""
    out: list[Param] = []
    pos = 0
    for piece in text.split(","):
        bare = piece.strip(" ")
        if bare.isidentifier() and bare.isascii():   # a name between spaces: _PIECE's
            name, ty, end = _intern(bare), None, 0   # match without the regex
            start = base + pos + len(piece) - len(piece.lstrip(" ")) + 1
        else:
            m = _PIECE.fullmatch(piece)
            if m is None:
                return None
            name, ty = _intern(m.group(1)), m.group(2)
            start = base + pos + m.start(1) + 1
            end = base + pos + m.end(2) + 1 if ty is not None else 0
        if name in reserved or (ty is not None and (ty in reserved or ty not in PARAM_TYPES)):
            return None
        names.append(_new(Span, (n, start, n, start + len(name))))
        if ty is None:
            out.append(_param(name, None, names[-1], (), "string", None))
        else:
            out.append(_param(name, None, _new(Span, (n, start, n, end)), (), ty, None))
        pos += len(piece) + 1
    return tuple(out)


def read_symbols(chunk: str, line: int, first: bool) -> Symbols | None:
    """The chunk's symbols, as the symbol index's walk of its parse tree gives them, when
    the chunk has the one-declaration-per-line layout; None otherwise (lark then)."""
    if _ODD_SPACE.search(chunk) is not None or "/*" in chunk:
        return None
    sym = Symbols()
    if _lines(chunk, line, first, GoalNode, sym, record=False) is not None:
        return sym
    if first:
        return None
    head = _FIRST_WORD.match(chunk)
    if head is None or head.group(1) not in fast_org.KEYWORDS:
        return None
    r = fast_org.read_symbols(chunk, line, _reserved())
    if r is None:
        return None
    sym = Symbols()
    sym.out, sym.pending = r.out, r.pending
    return sym


GOAL_LINES: list[dict[tuple[int, str], tuple[Any, ...]]] = [{}, {}]
"""What the language server's parser read from each goal line, by (read line, text):
the previous version's (looked up) and this version's (filled). A leaf's node is shared
between versions: nodes are not changed once built. Rotated by :func:`next_version`."""


def next_version() -> None:
    """A new version is read: the last version that read goal lines gives the ones to
    reuse (a version that read none - an edit outside the tree - keeps the older ones)."""
    if GOAL_LINES[1]:
        GOAL_LINES[0], GOAL_LINES[1] = GOAL_LINES[1], {}


READ_SYMBOLS: dict[tuple[int, str], Symbols] = {}
"""The symbols of the chunks the language server's parser read with the line reader
(filled by :func:`read_with_symbols`) that the index has not taken yet: it takes them
instead of reading the chunk a second time. Keyed by (first read line, text), which
decide them; after each version only the pieces still in the text are kept."""

SAME_AS: dict[tuple[int, str], tuple[int, str]] = {}
"""The pieces of the parser's last version that are an earlier version's with blank
lines added or removed (by read line and text: the new key to the one it was read as),
not read again: the index keeps its piece for them too."""


def take_symbols(at: int, chunk: str) -> Symbols | None:
    """The symbols the parser read of the piece ``chunk`` at read line ``at``
    (gmodsctl/model/lines.py), at its read lines (taken: the index asks once)."""
    return READ_SYMBOLS.pop((at, chunk), None)




def _trigger_chunk(chunk: str, line: int) -> tuple[list[Any], Symbols] | None:
    """A piece that is one trigger line (the commonest piece of a large model), read
    without the line reader's loop: what ``_lines`` gives for it (tested equal)."""
    row = chunk[:-1] if chunk.endswith("\n") else chunk
    if "\n" in row:
        return None
    m = _TRIGGER_LINE.fullmatch(row)
    if m is None:
        return None
    trig = _trigger(m, line, _reserved())
    if trig is None:
        return None
    sym = Symbols()
    sym.one_line = True     # event, keys, source, target: in column order on one line
    source, target = trig.source, trig.target
    if trig.keys:
        sym.out = [("event", trig.event, trig.event_span, True, source),
                   *[("key", k, sp, False, target)
                     for k, sp in zip(trig.keys, trig.key_spans, strict=True)],
                   ("goal", source, trig.source_span, False, None),
                   ("goal", target, trig.target_span, False, None)]
    else:
        sym.out = [("event", trig.event, trig.event_span, True, source),
                   ("goal", source, trig.source_span, False, None),
                   ("goal", target, trig.target_span, False, None)]
    return [trig], sym


def read_with_symbols(chunk: str, line: int, first: bool) -> list[Any] | None:
    """:func:`read`, keeping the chunk's symbols in :data:`READ_SYMBOLS` when the line
    reader took it (one pass for the model and the index)."""
    if not first and chunk.startswith("trigger") and "/*" not in chunk and \
            _ODD_SPACE.search(chunk) is None:
        one = _trigger_chunk(chunk, line)
        if one is not None:
            READ_SYMBOLS[(line, chunk)] = one[1]
            return one[0]
    if _ODD_SPACE.search(chunk) is None and "/*" not in chunk:
        sym = Symbols()
        got = _lines(chunk, line, first, GoalNode, sym)
        if got is not None:
            READ_SYMBOLS[(line, chunk)] = sym
            return got
        head = _FIRST_WORD.match(chunk) if not first else None
        if head is not None and head.group(1) in fast_org.KEYWORDS:
            r = fast_org.read_symbols(chunk, line, _reserved())
            if r is None:
                return None
            sym = Symbols()
            sym.out, sym.pending = r.out, r.pending
            READ_SYMBOLS[(line, chunk)] = sym
            return r.result
    return read(chunk, line, first)


def read_lines(chunk: str, rows: Sequence[int], first: bool) -> list[Any] | None:
    """:func:`read_with_symbols` of a piece in the one-declaration-per-line layout, each
    line read at its own read line (``rows``, gmodsctl/model/lines.py: not consecutive
    once lines were added between others); None for any other layout."""
    if _ODD_SPACE.search(chunk) is not None or "/*" in chunk:
        return None
    sym = Symbols()
    got = _lines(chunk, rows[0], first, GoalNode, sym, rows=rows)
    if got is not None:
        READ_SYMBOLS[(rows[0], chunk)] = sym
    return got


def read(chunk: str, line: int, first: bool) -> list[Any] | None:
    """What the grammar's callbacks give for ``chunk`` (a piece of
    :func:`~gmodsctl.parse.gmods.split_chunks`, starting at ``line``): the statements,
    and for the ``first`` chunk the model declaration before them; None when the chunk is
    outside the subset (lark reads it then)."""
    if _ODD_SPACE.search(chunk) is not None or "/*" in chunk:
        return None
    if not first and chunk.startswith("trigger"):
        one = _trigger_chunk(chunk, line)
        if one is not None:
            return one[0]
    got = _lines(chunk, line, first, GoalNode)
    if got is not None:
        return got
    if not first:
        head = _FIRST_WORD.match(chunk)
        if head is not None and head.group(1) in fast_org.KEYWORDS:
            return fast_org.read(chunk, line, _reserved())
    toks = _tokens(chunk, line)
    if toks is None:
        return None
    r = _Reader(toks, GoalNode)
    try:
        out: list[Any] = []
        if first:
            kw = r.word("model")
            name = r.name()
            out.append(("model", name[1], _between(kw, name), ()))
        return out + r.statements()
    except _GiveUp:
        return None


__all__ = ["READ_SYMBOLS", "SAME_AS", "Symbols", "read", "read_lines", "read_symbols",
           "read_with_symbols", "take_symbols"]
