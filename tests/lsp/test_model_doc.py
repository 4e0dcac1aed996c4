"""The language server's analyses of a model, as pure functions of the text."""

from __future__ import annotations

from pathlib import Path

import pytest

from gmodsctl.check.lint import lint_text
from gmodsctl.lsp.model_doc import (
    KEYWORDS,
    ModelDoc,
    RenameError,
    TextEdit,
    code_actions,
    completion,
    definition,
    hover,
    rename,
)
from gmodsctl.model.span import Span

ROOT = Path(__file__).resolve().parents[2]
SPECS = sorted(ROOT.glob("specs/*.gmods"))


def apply(text: str, edits: list[TextEdit]) -> str:
    lines = text.split("\n")
    for e in sorted(edits, key=lambda e: e.span, reverse=True):
        s = e.span
        line = lines[s.line - 1]
        lines[s.line - 1] = line[:s.col - 1] + e.text + line[s.end_col - 1:]
    return "\n".join(lines)


def _codes(text: str) -> list[tuple[str, int]]:
    return sorted((d.code, d.span.line) for d in lint_text(text).diagnostics)


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_rename_every_symbol_keeps_the_meaning(path: Path) -> None:
    """Renaming any declared name changes no diagnostic, really renames (the old name is
    gone from the model) and renaming back restores the text byte for byte."""
    text = path.read_text()
    doc = ModelDoc(text)
    assert doc.index is not None
    seen: set[tuple[str, str]] = set()
    for occ in doc.index.occurrences:
        if not occ.definition or occ.kind in ("model", "variable") or \
                (occ.kind, occ.name) in seen or occ.name in KEYWORDS:
            continue
        seen.add((occ.kind, occ.name))
        new = f"zz_{occ.name}"
        _, edits = rename(doc, occ.span.line, occ.span.col, new)
        renamed = apply(text, edits)
        assert _codes(renamed) == _codes(text), (occ.kind, occ.name)
        again = ModelDoc(renamed)
        assert again.index is not None
        assert not again.index.definitions(occ.kind, occ.name)
        assert again.index.definitions(occ.kind, new)
        _, back = rename(again, occ.span.line, occ.span.col, occ.name)
        assert apply(renamed, back) == text
    assert {k for k, _ in seen} >= {"goal", "role", "capability"}


def test_rename_refuses_bad_names_and_clashes() -> None:
    text = (ROOT / "specs/ied.gmods").read_text()
    doc = ModelDoc(text)
    line = next(i for i, x in enumerate(text.split("\n"), 1) if "goal PatrolArea" in x)
    col = text.split("\n")[line - 1].index("PatrolArea") + 1
    for bad in ("9lives", "goal", "two words", ""):
        with pytest.raises(RenameError):
            rename(doc, line, col, bad)
    with pytest.raises(RenameError, match="already a goal"):
        rename(doc, line, col, "DivideArea")


def _at(text: str, needle: str, offset: int = 0) -> tuple[int, int]:
    i = text.index(needle) + offset
    line = text.count("\n", 0, i) + 1
    return line, i - (text.rfind("\n", 0, i) + 1) + 1


MODEL = """model m
goal Root(area) and {
    goal Split(area)
    goal Work(area, sector)
    goal Lone(area, spot)
}
trigger go(sector, area) : Split -> Work
trigger nothing : Split -> Lone
capability dig
attribute speed : quality higher
role Digger { achieves Work, Lone requires dig needs speed
              goodness = agent.speed * (if goal.sector == "a" then 1 else 0.5) }
role Splitter { achieves Split }
agent a1 { possesses dig = 1 has speed = 0.5 }
"""


def test_hover_says_where_each_key_comes_from() -> None:
    doc = ModelDoc(MODEL)
    _, text = hover(doc, *_at(MODEL, "goal Work", 6)) or (None, "")
    assert "`area` — from parent `Root` and trigger `go` (both)" in text
    assert "`sector` — from trigger `go`" in text
    assert "achieved by: `Digger`" in text
    _, text = hover(doc, *_at(MODEL, "goal Lone", 6)) or (None, "")
    assert "`spot` — from **no source** (C5.1)" in text
    _, text = hover(doc, *_at(MODEL, "role Digger", 6)) or (None, "")
    assert "agent.speed * (if goal.sector" in text and "requires: `dig`" in text
    _, text = hover(doc, *_at(MODEL, "capability dig", 12)) or (None, "")
    assert "required by: `Digger`" in text and "agent `a1`" in text


def test_definition_from_an_expression() -> None:
    doc = ModelDoc(MODEL)
    assert definition(doc, *_at(MODEL, "agent.speed", 7)) == [
        Span(*_at(MODEL, "attribute speed", 10), *_at(MODEL, "attribute speed", 15))]


def test_completion_in_context() -> None:
    doc = ModelDoc(MODEL)
    labels = {c.label for c in completion(doc, *_at(MODEL, "speed * (", 0))}
    assert labels == {"dig", "speed"}  # after `agent.`: what an agent can have
    labels = {c.label for c in completion(doc, *_at(MODEL, "sector == ", 0))}
    assert labels == {"spec", "area", "sector", "spot"}  # keys of Work and Lone
    labels = {c.label for c in completion(doc, *_at(MODEL, "Work, Lone", 0))}
    assert "Work" in labels and "dig" not in labels
    broken = MODEL + "role R { requires "
    labels = {c.label for c in completion(ModelDoc(broken), broken.count("\n") + 1, 20,
                                          last_good=doc)}
    assert labels == {"dig"}  # names from the last version that parsed


def test_quick_fix_adds_the_missing_key_to_the_trigger() -> None:
    doc = ModelDoc(MODEL)
    [(title, d, edits)] = [a for a in code_actions(doc, Span(1, 1, 99, 1))
                           if a[1].code == "C5.1"]
    assert title == "add 'spot' to the keys of trigger 'nothing'"
    fixed = apply(MODEL, edits)
    assert "trigger nothing(spot) : Split -> Lone" in fixed
    assert "C5.1" not in {c for c, _ in _codes(fixed)}
    typo = MODEL.replace("achieves Split", "achieves Splt")
    [(title, _, edits)] = [a for a in code_actions(ModelDoc(typo), Span(1, 1, 99, 1))
                           if a[1].code == "unknown-name"]
    assert apply(typo, edits) == MODEL


def test_completion_is_ranked_by_the_typed_prefix_and_capped() -> None:
    """(issue 24) 10,000 goals: the best matches of the prefix, at most MAX_COMPLETIONS."""
    from gmodsctl.lsp.server import MAX_COMPLETIONS, _typed_prefix, rank_completions

    pairs = [(f"Goal{i}", "goal") for i in range(10_000)] + [("goal", "keyword"),
                                                             ("MyGoal7", "goal")]
    got = rank_completions(pairs, "Goal7")
    assert got[0] == ("Goal7", "goal") and ("MyGoal7", "goal") in got
    assert all(label.lower().find("goal7") >= 0 for label, _ in got)
    assert got.index(("MyGoal7", "goal")) > got.index(("Goal799", "goal"))  # prefix first
    assert len(rank_completions(pairs, "")) == len(pairs) > MAX_COMPLETIONS
    assert _typed_prefix("model m\nrole R { achieves Pat", 2, 26) == "Pat"
    assert _typed_prefix("x", 9, 1) == ""


def test_the_partial_sort_is_the_ranking_cut() -> None:
    """best_completions (what the server sends) is rank_completions' first items."""
    from gmodsctl.lsp.server import best_completions, rank_completions

    pairs = [(f"{p}{i}", k) for i in range(300) for p, k in (("Goal", "goal"), ("goAl", "key"),
                                                             ("xGoal", "role"))]
    for prefix in ("", "G", "Goal1", "goal", "oal2", "zz", "Goal29"):
        for cap in (1, 5, 100, 1000):
            full = rank_completions(pairs, prefix)
            assert best_completions(pairs, prefix, cap) == (full[:cap], len(full))


TYPED = """model typed
goal Root(distance) and {
    goal Go(distance : number in [0, 100], flag : bool)
}
trigger go(flag) : Root -> Go
"""


def test_hover_shows_a_keys_type() -> None:
    doc = ModelDoc(TYPED)
    _, text = hover(doc, *_at(TYPED, "goal Go", 6)) or (None, "")
    assert "`distance : number in [0, 100]` — from parent `Root`" in text
    assert "`flag : bool` — from trigger `go`" in text
    _, text = hover(doc, *_at(TYPED, "go(flag)", 3)) or (None, "")
    assert "`Go`: from trigger `go` — true or false" in text


def test_a_key_of_many_goals_hovers_as_a_short_list() -> None:
    """(issue 24) A key 30 goals share: 20 listed, then a count; events likewise."""
    from gmodsctl.lsp.model_doc import HOVER_LIST, ModelDoc, hover

    goals = "\n".join(f"    goal G{i}(k)" for i in range(30))
    trigs = "\n".join(f"trigger e{i}(k) : G0 -> G{i}" for i in range(1, 30))
    text = f"model m\ngoal Root(k) and {{\n{goals}\n}}\n{trigs}\n"
    doc = ModelDoc(text)
    got = hover(doc, 2, len("goal Root(") + 1)
    assert got is not None
    body = got[1]
    assert body.count("\n- `G") + body.count("\n- `Root`") == HOVER_LIST
    assert f"and {31 - HOVER_LIST} more goals" in body
    assert "(29 events)" in body


def test_completion_lists_are_shared_per_model_and_ranked_once() -> None:
    """(issue 24) The same model and place give the very same list (the server ranks it
    once per prefix); so does another version with the same names (session 18), and one
    with other names gets its own."""
    from gmodsctl.lsp.model_doc import ModelDoc, completion
    from gmodsctl.lsp.server import _ranked, best_completions

    text = "model m\ngoal Root and {\n    goal A\n    goal B\n}\nrole R { achieves A }\n"
    doc = ModelDoc(text)
    line, col = 6, len("role R { achieves ") + 1
    first = completion(doc, line, col)
    assert completion(doc, line, col) is first
    assert [c.label for c in first] == ["Root", "A", "B"]
    other = ModelDoc(text + "\n")
    again = completion(other, line, col)
    assert again is first
    assert [c.label for c in completion(ModelDoc(text.replace("goal B", "goal C")), line,
                                        col)] == ["Root", "A", "C"]
    want = best_completions(dict.fromkeys((c.label, c.kind) for c in again), "", 100)
    assert _ranked(again, "") == want
    assert _ranked(again, "") is _ranked(again, "")
    assert _ranked(again, "B") == best_completions([("B", "goal")], "B", 100) != want


def test_a_completion_list_outlives_an_edit_that_keeps_its_names() -> None:
    """(issue 24) The list of goals is the same object after an edit of a role (the
    version keeps the goals' very tuple), so the server does not make and rank 10,000
    names again; an edit of the goals gives a new list with the new names."""
    from gmodsctl.lsp.model_doc import ModelDoc, completion
    from gmodsctl.parse.gmods import IncrementalParser

    text = ("model m\ngoal Root and {\n    goal A\n    goal B\n}\ncapability c\n"
            "role R { achieves A }\nrole S { achieves B requires c }\n")
    parser = IncrementalParser()
    line, col = 7, len("role R { achieves ") + 1
    first = completion(ModelDoc(text, parser=parser), line, col)
    edited = text.replace("achieves B requires c", "achieves A requires c")
    doc = ModelDoc(edited, parser=parser)
    assert doc.model is not None and completion(doc, line, col) is first
    keyed = edited.replace("goal B\n", "goal B(k)\n")     # other goal objects, same names
    assert completion(ModelDoc(keyed, parser=parser), line, col) is first
    renamed = keyed.replace("goal B(k)", "goal Bee(k)")
    got = completion(ModelDoc(renamed, parser=parser), line, col)
    assert got is not first and [c.label for c in got] == ["Root", "A", "Bee"]
