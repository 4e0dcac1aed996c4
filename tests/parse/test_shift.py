"""A piece copied with its spans moved (gmodsctl/parse/shift.py: how lark reads a piece
at a read line) equals reading the piece there, every span included, for every piece of
every shipped and test model; and lines added or removed move nothing in the language
server's parser (read lines, gmodsctl/model/lines.py), whose parser, checks and index
then answer as a fresh read does."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest

from gmodsctl.check.checkers import RuleCache, check_model
from gmodsctl.model.lines import line_map
from gmodsctl.model.span import Span
from gmodsctl.model.spec import Trigger
from gmodsctl.parse import ParseFailure, fast, parse_model
from gmodsctl.parse import shift as S
from gmodsctl.parse.gmods import IncrementalParser, split_chunks, text_lines
from gmodsctl.parse.symbols import IncrementalIndex, build_index
from tests.conftest import model_texts

ROOT = Path(__file__).resolve().parents[2]
MODELS = model_texts()


def _layout(x: Any) -> Any:
    """Every value and every span of ``x``, in order (== on the model skips spans)."""
    if isinstance(x, Span):
        return ("span", tuple(x))
    if isinstance(x, str | int | float | bool) or x is None:
        return x
    if isinstance(x, tuple | list):
        return [type(x).__name__, *map(_layout, x)]
    if isinstance(x, dict):
        return {k: _layout(v) for k, v in x.items()}
    if dataclasses.is_dataclass(x):
        return [type(x).__name__, *(_layout(getattr(x, f.name)) for f in dataclasses.fields(x))]
    raise AssertionError(f"unexpected {type(x)}")


def _read(chunk: str, line: int) -> list[Any] | None:
    got = fast.read(chunk, line, False)
    if got is None:
        from gmodsctl.parse import lark_build

        got = lark_build.parse_chunk(chunk, line, False)
    return got


def _pieces() -> list[tuple[int, str]]:
    out = []
    for text in MODELS:
        chunks = split_chunks(text)
        assert chunks is not None
        out.extend(chunks[1:])
    return out


PIECES = _pieces()


def test_a_moved_copy_is_the_piece_read_where_it_stands() -> None:
    assert len(PIECES) > 100
    for line, chunk in PIECES:
        here = _read(chunk, line)
        assert here is not None
        for d in (1, 7, -(line - 1)):
            there = _read(chunk, line + d)
            assert _layout(S.Shift(d)(here)) == _layout(there), chunk


def test_a_shift_that_forgets_a_span_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """The seeded bug: the trigger copy leaves the keys' spans where they were."""
    def sloppy(sh: S.Shift, t: Any) -> Any:
        return dataclasses.replace(t, span=sh.span(t.span), source_span=sh.span(t.source_span),
                                   target_span=sh.span(t.target_span),
                                   event_span=sh.span(t.event_span))

    monkeypatch.setitem(S._FAST, Trigger, sloppy)
    caught = 0
    for line, chunk in PIECES:
        if not chunk.startswith("trigger") or "(" not in chunk.split(":")[0]:
            continue
        here = _read(chunk, line)
        caught += _layout(S.Shift(3)(here)) != _layout(_read(chunk, line + 3))
    assert caught > 0


def _shifted(text: str, at: int, add: str) -> str:
    lines = text.split("\n")
    return "\n".join(lines[:at] + [add] + lines[at:])


@pytest.mark.parametrize("which", range(len(MODELS)))
def test_lines_added_above_are_copied_not_read(which: int,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    """A blank line (then a comment line) near the top: no piece but the edited first is
    read again, every other declaration is the very object it was (read lines,
    gmodsctl/model/lines.py), and the parser, the checks and the index answer as for a
    fresh read of the new text."""
    text = MODELS[which]
    parser, rules, index = IncrementalParser(), RuleCache(), IncrementalIndex()
    check_model(parser.parse(text), rules)
    index.build(text, parser._lines).warm()  # type: ignore[union-attr]
    reads: list[int] = []
    def counting(real: Any) -> Any:
        def read(chunk: str, line: int, first: bool) -> Any:
            reads.append(line)
            return real(chunk, line, first)
        return read

    for name in ("read", "read_with_symbols"):
        monkeypatch.setattr(fast, name, counting(getattr(fast, name)))
    last = parser._model
    assert last is not None
    for new in (_shifted(text, 1, ""), _shifted(_shifted(text, 1, ""), 1, "// a comment"),
                text):
        reads.clear()
        got = parser.parse(new)
        lm = line_map(got)
        assert lm is not None
        assert set(reads) <= {lm.read_line(1)}, reads      # only the edited first piece
        for f in ("goals", "triggers", "roles", "pmfs", "properties", "agents"):
            assert all(a is b for a, b in zip(getattr(last, f), getattr(got, f),
                                              strict=True)), f
        fresh = parse_model(new)
        assert _layout(text_lines(got)) == _layout(fresh)
        diags = check_model(got, rules)
        assert [(d.code, d.span, d.message) for d in diags] == \
            [(d.code, d.span, d.message) for d in check_model(fresh)]
        assert rules.parts.rechecked <= sum(1 for _ in diags)
        ix, whole = index.build(new, parser._lines), build_index(new)
        assert ix == whole and ix is not None and whole is not None
        for o in {whole.key(o): o for o in whole.occurrences}.values():
            assert ix.same(o) == whole.same(o)
            assert ix.at(o.span.line, o.span.col) == whole.at(o.span.line, o.span.col)


def test_an_edit_in_a_moved_tree_is_patched(monkeypatch: pytest.MonkeyPatch) -> None:
    """After lines move a goal tree, an edit of a leaf line in it is still patched (its
    nodes are moved then: only that line is read), and equals a fresh parse."""
    text = (ROOT / "specs" / "ied.gmods").read_text()
    parser = IncrementalParser()
    parser.parse(text)
    moved = _shifted(text, 1, "")
    before = parser._model
    after = parser.parse(moved)
    assert before is not None and after.goals == before.goals and \
        all(a is b for a, b in zip(before.goals, after.goals, strict=True))  # as read
    leaf = next(ln for ln in moved.split("\n") if ln.startswith("        goal ") and
                "{" not in ln and "(" in ln)
    edited = moved.replace(leaf, leaf.replace(")", ", extra)", 1), 1)
    reads: list[str] = []
    real = fast.read

    def read(chunk: str, line: int, first: bool) -> Any:
        reads.append(chunk)
        return real(chunk, line, first)

    monkeypatch.setattr(fast, "read", read)
    got = parser.parse(edited)
    assert reads == [leaf.replace(")", ", extra)", 1)]
    assert _layout(text_lines(got)) == _layout(parse_model(edited))


def _enter_in_a_tree(text: str) -> str | None:
    """The text with a blank line after a nested goal line in the middle of a goal tree
    the line reader takes (one lark reads is read again whole), or None."""
    lines = text.split("\n")
    inside = [i for i, ln in enumerate(lines) if ln.startswith("    ") and
              ln.lstrip().startswith("goal ")]
    if len(inside) < 2:
        return None
    at = inside[len(inside) // 2]
    chunks = split_chunks(text)
    assert chunks is not None
    first, piece = next((ln, c) for ln, c in reversed(chunks) if ln <= at + 1)
    if fast.read(piece, first, False) is None:
        return None
    return "\n".join(lines[:at + 1] + [""] + lines[at + 1:])


TREES = [(t, new) for t in MODELS if (new := _enter_in_a_tree(t)) is not None]


@pytest.mark.parametrize("which", range(0, len(TREES), 2))
def test_blank_lines_in_a_tree_read_nothing_again(which: int,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Blank lines added and removed in a goal tree, several versions with no request
    between: no piece is read again (each is the last one's: gmodsctl/parse/layout.py),
    and the index, built only then, keeps its tree piece and answers as a fresh one."""
    text, new = TREES[which]
    parser, index = IncrementalParser(), IncrementalIndex()
    before = parser.parse(text)
    ix0 = index.build(text, parser._lines)
    assert ix0 is not None
    twice = _enter_in_a_tree(new) or new
    reads: list[str] = []

    def counting(real: Any) -> Any:
        def read(chunk: str, *args: Any) -> Any:
            reads.append(chunk)
            return real(chunk, *args)
        return read

    for name in ("read", "read_with_symbols", "read_lines"):
        monkeypatch.setattr(fast, name, counting(getattr(fast, name)))
    for version in (new, twice, new):
        got = parser.parse(version)
        assert all(a is b for a, b in zip(before.goals, got.goals, strict=True))
    assert reads == []
    ix, whole = index.build(new, parser._lines), build_index(new)
    assert ix is not None and whole is not None and ix == whole
    assert {id(p) for p in ix._pieces} <= {id(p) for p in ix0._pieces}
    assert [(d.code, d.span, d.message) for d in check_model(got)] == \
        [(d.code, d.span, d.message) for d in check_model(parse_model(new))]


@pytest.mark.parametrize("which", range(len(TREES)))
def test_an_enter_in_a_tree_rechecks_only_what_has_diagnostics(which: int) -> None:
    """A blank line inside a goal tree: the tree is read again, each goal line from
    the last version's reading of it (its read line did not change: model/lines.py),
    so every spec goal is the very object it was, the checks check nothing again, and
    the diagnostics are a fresh read's."""
    text, new = TREES[which]
    parser, rules, index = IncrementalParser(), RuleCache(), IncrementalIndex()
    before = parser.parse(text)
    check_model(before, rules)
    ix0 = index.build(text, parser._lines)
    assert ix0 is not None
    after = parser.parse(new)
    assert all(a is b for a, b in zip(before.goals, after.goals, strict=True))
    diags = check_model(after, rules)
    assert [(d.code, d.span, d.message) for d in diags] == \
        [(d.code, d.span, d.message) for d in check_model(parse_model(new))]
    assert rules.parts.rechecked == 0
    # the index: the tree's piece, read again at the same read lines, is the same piece
    # (kept at its read lines), and every answer is a fresh index's
    ix, whole = index.build(new, parser._lines), build_index(new)
    assert ix is not None and whole is not None and ix == whole
    assert len({id(p) for p in ix._pieces} & {id(p) for p in ix0._pieces}) == \
        len(ix._pieces)
    for o in {whole.key(o): o for o in whole.occurrences}.values():
        assert ix.same(o) == whole.same(o)
        assert ix.at(o.span.line, o.span.col) == whole.at(o.span.line, o.span.col)


def test_an_enter_after_a_patched_line_still_reuses_the_tree() -> None:
    """An edit outside the tree, a one-line edit in the tree (patched), the first request
    after it (the index reads that line again), then a blank line in the tree: the goal
    lines read before are reused, so the checks see only what the edit touched. A
    regression: the index's one-line read replaced the parser's record of the tree's
    lines, and the Enter then re-checked every goal (0.6 s at 10,000 goals)."""
    from gmodsctl.lsp.model_doc import ModelDoc

    teams = range(36)          # 36 teams of 10 leaves, each leaf but the first triggered
    text = "model m\ncapability work\ngoal Root(mission) and {\n" + "".join(
        f"    goal Team{t}(mission) and {{\n        goal Lead{t}(mission)\n" + "".join(
            f"        goal Task{t}_{i}(mission, spot)\n" for i in range(1, 10)) + "    }\n"
        for t in teams) + "}\n" + "".join(
        f"trigger go{t}_{i}(spot) : Lead{t} -> Task{t}_{i}\n" for t in teams
        for i in range(1, 10)) + "".join(
        f"role Worker{t} {{ achieves Lead{t}, " + ", ".join(
            f"Task{t}_{i}" for i in range(1, 10)) + " requires work }\n" for t in teams)
    parser, index, rules = IncrementalParser(), IncrementalIndex(), RuleCache()

    def analyse(t: str) -> ModelDoc:
        doc = ModelDoc(t, "m.gmods", None, parser, index, rules)
        assert doc.index is not None
        doc.index.at(5, 3)
        return doc

    assert not analyse(text).diagnostics
    analyse(text.replace("requires work }", "requires work, move }", 1))  # a role edit
    analyse(text)
    edited = text.replace("goal Task0_1(mission, spot)", "goal Task0_1(mission, spott)")
    analyse(edited)                      # patched: one line read
    last = analyse(text).model
    lines = text.split("\n")
    at = next(i for i, ln in enumerate(lines) if "goal Task20_3(" in ln) + 1
    entered = "\n".join([*lines[:at], "", *lines[at:]])
    doc = analyse(entered)
    assert last is not None and doc.model is not None
    lm = line_map(last)
    assert lm is not None
    above = [(g, h) for g, h in zip(last.goals, doc.model.goals, strict=True)
             if lm.line(g.span.line) <= at and g.name != "Task0_1"]
    assert len(above) > 200 and all(g is h for g, h in above)   # the very spec goals
    assert rules.parts.rechecked <= 20, rules.parts.rechecked
    assert [(d.code, d.span, d.message) for d in doc.diagnostics] == \
        [(d.code, d.span, d.message) for d in check_model(parse_model(entered))]


def test_after_a_syntax_error_in_a_tree_its_lines_are_reused() -> None:
    """A goal typed in a goal tree goes through versions that do not parse; the first
    good one after them reads the tree's lines from the last good reading (the lines
    read before the line reader gave up are not kept for it), so every other spec goal
    is the very object it was and the checks check little again. A regression: the
    lines read up to the error stood for the last version, and every goal below it was
    read and checked again (0.6 s at 10,000 goals)."""
    text = (ROOT / "specs" / "ied.gmods").read_text()
    at = _enter_in_a_tree(text)
    assert at is not None
    lines = text.split("\n")
    row = next(i for i, (a, b) in enumerate(zip(lines, at.split("\n"), strict=False))
               if a != b)
    parser, rules = IncrementalParser(), RuleCache()
    before = parser.parse(text)
    check_model(before, rules)
    for typed in ("        go", "        goal", "        goal Fresh("):
        with pytest.raises(ParseFailure):
            parser.parse("\n".join([*lines[:row], typed, *lines[row:]]))
    version = "\n".join([*lines[:row], "        goal Fresh", *lines[row:]])
    after = parser.parse(version)
    diags = check_model(after, rules)
    assert [(d.code, d.span, d.message) for d in diags] == \
        [(d.code, d.span, d.message) for d in check_model(parse_model(version))]
    same = {id(g) for g in before.goals} & {id(g) for g in after.goals}
    assert len(same) >= len(before.goals) - 3        # the new goal's parent and path
    assert rules.parts.rechecked <= 40, rules.parts.rechecked
