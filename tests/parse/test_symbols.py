"""The symbol index behind the language server: every occurrence is where it says, and
every declaration of the parsed model is indexed."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from gmodsctl.lsp.model_doc import KEYWORDS
from gmodsctl.parse import parse_model
from gmodsctl.parse.grammars import grammar_text
from gmodsctl.parse.symbols import build_index

ROOT = Path(__file__).resolve().parents[2]
MODELS = sorted([*ROOT.glob("specs/*.gmods"), *ROOT.glob("examples/*/*.gmods"),
                 *ROOT.glob("tests/models/fixed/*.gmods")])


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.name)
def test_every_occurrence_spans_its_name(path: Path) -> None:
    text = path.read_text()
    lines = text.split("\n")
    ix = build_index(text)
    assert ix is not None and ix.occurrences
    for o in ix.occurrences:
        s = o.span
        assert s.line == s.end_line
        assert lines[s.line - 1][s.col - 1:s.end_col - 1] == o.name, o


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.name)
def test_every_declaration_is_indexed(path: Path) -> None:
    text = path.read_text()
    m = parse_model(text)
    ix = build_index(text)
    assert ix is not None
    defs = {(o.kind, o.name) for o in ix.occurrences if o.definition}
    want = {("goal", g.name) for g in m.goals} | {("role", r.name) for r in m.roles}
    want |= {("capability", c.name) for c in m.capabilities}
    want |= {("attribute", a.name) for a in m.attributes}
    want |= {("pmf", p.name) for p in m.pmfs} | {("table", t.name) for t in m.tables}
    want |= {("agenttype", t.name) for t in m.agent_types}
    # `agents robot[1..3]` declares robot1..robot3 under the one written name
    code = re.sub(r"//[^\n]*", "", text)
    want |= {("agent", a.name) for a in m.agents if re.search(rf"\b{a.name}\b", code)}
    want |= {("event", t.event) for t in m.triggers}
    want |= {("key", k) for g in m.goals for k in g.keys}
    want |= {("property", p.name) for p in m.properties}
    assert want <= defs, want - defs
    # every reference to a goal names a goal of the model (no misclassified names)
    goals = {g.name for g in m.goals}
    assert {o.name for o in ix.occurrences if o.kind == "goal"} <= goals
    keys = {k for g in m.goals for k in g.keys} | {k for t in m.triggers for k in t.keys}
    assert {o.name for o in ix.occurrences if o.kind == "key"} <= keys


def test_variables_resolve_to_their_binder() -> None:
    text = ("model m\ngoal A(x)\nproperty P : always forall a in A: "
            "(forall a in A: a.x == a.x) and a.x == \"1\"\n")
    ix = build_index(text)
    assert ix is not None
    binders = [o for o in ix.occurrences if o.kind == "variable" and o.definition]
    assert len(binders) == 2
    inner, outer = sorted(binders, key=lambda o: o.span.col, reverse=True)
    uses = [o for o in ix.occurrences if o.kind == "variable" and not o.definition]
    assert [u.scope for u in uses] == [inner.scope, inner.scope, outer.scope]


def test_keyword_list_matches_the_grammar() -> None:
    grammar = grammar_text("gmods.lark")
    literals = set(re.findall(r'"([a-z]+)"', grammar))
    assert literals == set(KEYWORDS)


def test_unparsable_text_has_no_index() -> None:
    assert build_index("model m\ngoal A and {\n") is None


def test_the_incremental_index_equals_the_whole_one() -> None:
    """The language server's index after edits (only changed declarations re-parsed)
    equals build_index of the whole text: specs, an edit inside a goal block, an added
    and a removed declaration, a piece that does not parse (the whole-text fallback)."""
    from gmodsctl.parse.symbols import IncrementalIndex, build_index

    ix = IncrementalIndex()
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        text = path.read_text(encoding="utf-8")
        edits = [text, text.replace("goal ", "goal  ", 2),
                 text + "capability extra_one\n",
                 text.replace("\ncapability ", "\n// capability ", 1),
                 text + "role Broken {\n"]
        for t in edits:
            assert ix.build(t) == build_index(t), (path.name, t[-40:])
