"""The outline (documentSymbol): the JSON the server writes equals what pygls writes
for the outline's DocumentSymbols as the server made them before the outline was kept
across versions (the reference below: every occurrence of the index, one object per
entry), over every corpus model; and across edits, entries and their JSON are reused
only where the outline of a fresh document equals them."""

from __future__ import annotations

import json
import sys

from hypothesis import given, settings
from hypothesis import strategies as st
from lsprotocol import types as L

from gmodsctl.check.checkers import RuleCache
from gmodsctl.lsp import model_doc as MD
from gmodsctl.lsp import server as S
from gmodsctl.model.lines import line_map
from gmodsctl.model.span import Span
from gmodsctl.parse.gmods import IncrementalParser
from gmodsctl.parse.symbols import IncrementalIndex
from tests.conftest import ROOT, model_texts

sys.path.insert(0, str(ROOT / "benchmarks"))
from lint_scale import generate  # type: ignore[import-not-found]  # noqa: E402


def _reference(doc: MD.ModelDoc) -> list[MD.Symbol]:
    """The outline as it was built before: a dict over every occurrence."""
    m, ix = doc.model, doc.index
    assert m is not None and ix is not None
    where = {(o.kind, o.name): o.span for o in ix.occurrences if o.definition}
    lm = line_map(m)

    def place(s: Span) -> Span:
        return lm.span(s) if lm is not None else s

    def goal(name: str) -> MD.Symbol:
        g = m.goal(name)
        detail = " ".join(x for x in (g.decomposition or "",
                                      f"({', '.join(g.keys)})" if g.keys else "") if x)
        keys = tuple(MD.Symbol(p.name, "key", place(p.span)) for p in g.params)
        kids = tuple(goal(c) for c in g.children)
        return MD.Symbol(name, "goal", where.get(("goal", name), place(g.span)), detail,
                         keys + kids)

    out = [goal(g.name) for g in m.goals if g.parent is None]
    out += [MD.Symbol(t.event, "event", place(t.event_span or t.span),
                      f"{t.source} {t.arrow} {t.target}") for t in m.triggers]
    for kind, names in (("capability", [c.name for c in m.capabilities]),
                        ("attribute", [a.name for a in m.attributes]),
                        ("characteristic", [c.name for c in m.characteristics]),
                        ("table", [t.name for t in m.tables]),
                        ("pmf", [p.name for p in m.pmfs]),
                        ("role", [r.name for r in m.roles]),
                        ("agenttype", [t.name for t in m.agent_types]),
                        ("agent", [a.name for a in m.agents]),
                        ("property", [p.name for p in m.properties])):
        out += [MD.Symbol(n, kind, where.get((kind, n), Span(1, 1, 1, 1))) for n in names]
    return out


def _pygls_json(symbols: list[MD.Symbol]) -> object:
    def conv(s: MD.Symbol) -> L.DocumentSymbol:
        r = S.to_range(s.span)
        return L.DocumentSymbol(s.name, S._SYMBOL_KIND.get(s.kind, L.SymbolKind.Variable),
                                r, r, detail=s.detail or None,
                                children=[conv(c) for c in s.children] or None)
    return json.loads(json.dumps(S.server.protocol._converter.unstructure(
        [conv(s) for s in symbols])))


class _Doc:
    """One open document's state across versions, as the server keeps it."""

    def __init__(self) -> None:
        self.parts = (IncrementalParser(), IncrementalIndex(), RuleCache(), MD.OutlineCache())

    def version(self, text: str) -> MD.ModelDoc:
        return MD.ModelDoc(text, "m.gmods", None, *self.parts)


def test_the_outline_json_is_pyglss_over_the_corpus() -> None:
    seen = 0
    for text in model_texts():
        doc = _Doc().version(text)
        if doc.model is None:
            continue
        assert json.loads(S.outline_json(doc)) == _pygls_json(_reference(doc))
        seen += 1
    assert seen > 20


EDIT = st.tuples(st.integers(0, 10**6), st.sampled_from(
    ["\n", "", "x", "spott", "  goal Extra(mission)\n", "// c\n"]), st.integers(0, 3))


@settings(max_examples=60, deadline=None)
@given(st.lists(EDIT, min_size=1, max_size=6))
def test_across_edits_the_outline_is_a_fresh_documents(edits: list[tuple[int, str, int]]
                                                      ) -> None:
    """Random edits of a 200-goal model (lines added and removed, names changed, lines
    that do not parse): at every version that parses, the kept outline and its JSON
    equal a fresh document's."""
    text = generate(200)
    kept = _Doc()
    for at, insert, cut in edits:
        k = at % (len(text) + 1)
        text = text[:k] + insert + text[k + cut:]
        doc = kept.version(text)
        if doc.model is None:
            continue
        fresh = _Doc().version(text)
        assert MD.document_symbols(doc) == MD.document_symbols(fresh)
        assert S.outline_json(doc) == S.outline_json(fresh)
        assert json.loads(S.outline_json(doc)) == _pygls_json(_reference(fresh))


def test_an_edit_keeps_every_other_entry() -> None:
    """A role edited, then a goal's key: every entry of what did not change is the
    very object it was, and its JSON is reused (not made again)."""
    text = generate(400)
    kept = _Doc()
    first = MD.document_symbols(d1 := kept.version(text))
    S.outline_json(d1)
    second = MD.document_symbols(d2 := kept.version(text.replace("achieves Lead0",
                                                                 "achieves Laed0")))
    assert all(a is b for a, b in zip(first, second, strict=True))
    S.outline_json(d2)
    rendered = dict(d2.outline_cache.rendered) if d2.outline_cache else {}
    assert len(rendered) > 1000                         # every entry's JSON is kept
    edited = text.replace("goal Task3_1(mission, spot)", "goal Task3_1(mission, spott)")
    third = MD.document_symbols(d3 := kept.version(edited))
    S.outline_json(d3)
    assert third[0] is not first[0]                      # the root's tree changed
    teams = {t.name: t for t in first[0].children if t.kind == "goal"}
    now = {t.name: t for t in third[0].children if t.kind == "goal"}
    assert now["Team3"] is not teams["Team3"]
    assert sum(now[n] is teams[n] for n in teams) == len(teams) - 1
    assert d3.outline_cache is not None
    reused = sum(1 for i, v in d3.outline_cache.rendered.items() if rendered.get(i) is v)
    assert reused >= 0.95 * len(d3.outline_cache.rendered)


def test_lines_added_above_move_every_entry_below() -> None:
    text = generate(100)
    kept = _Doc()
    before = MD.document_symbols(kept.version(text))
    after = MD.document_symbols(kept.version("\n" + text))
    placed = [(a, b) for a, b in zip(before, after, strict=True)
              if a.span != Span(1, 1, 1, 1)]     # (agents of a range have no name's place)
    assert len(placed) > 50
    assert all(a.span.line + 1 == b.span.line for a, b in placed)
