"""The language server's IncrementalParser gives exactly parse_model's result: the same
model, spans and diagnostics, or the same error, after any edit."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.check.checkers import check_model
from gmodsctl.parse import ParseFailure, parse_model
from gmodsctl.parse.cut import Split, _split_chunks
from gmodsctl.parse.gmods import IncrementalParser, split_chunks, text_lines

ROOT = Path(__file__).resolve().parents[2]
TEXTS = [p.read_text() for p in sorted(ROOT.glob("specs/*.gmods"))]
TEXTS.append("model m\n/* goal X\ngoal Y */\n@label(\"a\")\n@id(\"1\")\ngoal A(k)\n"
             "trigger t(k) : A -> A\n")


def _outcome(parse: object, text: str) -> object:
    try:
        m = parse(text)  # type: ignore[operator]
    except ParseFailure as f:
        return ("error", f.message, f.span)
    diags = [(d.code, d.span, d.message) for d in check_model(m)]   # (text lines)
    m = text_lines(m)       # the language server's model: read lines (model/lines.py)
    spans: list[object] = [(g.name, g.span) for g in m.goals]
    spans += [(t.event, t.span, t.key_spans) for t in m.triggers]
    spans += [(r.name, r.span, r.name_spans) for r in m.roles]
    return (m, spans, diags)


def test_chunks_cover_the_text_and_keep_annotations() -> None:
    for text in TEXTS:
        chunks = split_chunks(text)
        assert chunks is not None and "".join(c for _, c in chunks) == text
    chunks = split_chunks(TEXTS[-1])
    assert chunks is not None
    assert [c.split("\n")[0] for _, c in chunks] == [
        "model m", '@label("a")', "trigger t(k) : A -> A"]


EDIT = st.tuples(st.sampled_from(range(len(TEXTS))), st.integers(0, 10**6),
                 st.sampled_from(["delete-line", "duplicate-line", "insert", "delete-char",
                                  "newline"]),
                 st.sampled_from(["x", "{", "}", "(", ",", " ", "goal Z", "\n", "//", "/*",
                                  '"', "@a(\"q\")", "trigger"]))


def _same_index(got: object, whole: object) -> None:
    """Equal occurrences, and the same answers to go-to-definition and references."""
    from gmodsctl.parse.symbols import SymbolIndex

    assert got == whole
    if isinstance(got, SymbolIndex) and isinstance(whole, SymbolIndex):
        one_each = {SymbolIndex.key(o): o for o in whole.occurrences}   # per symbol
        for o in one_each.values():
            assert got.same(o) == whole.same(o)
            assert got.definitions(o.kind, o.name) == whole.definitions(o.kind, o.name)


@settings(max_examples=90, deadline=None)
@given(st.lists(EDIT, min_size=1, max_size=4))
def test_incremental_equals_full_parse(edits: list[tuple[int, int, str, str]]) -> None:
    """The parser and the index after edits of any kind (most do not parse)."""
    from gmodsctl.parse.symbols import IncrementalIndex, build_index

    parser, index = IncrementalParser(), IncrementalIndex()
    text = TEXTS[edits[0][0]]
    parser.parse(text)
    first = index.build(text, parser._lines)     # the parser's pieces as read
    if first is not None and first.occurrences:
        first.same(first.occurrences[0])
    for _, pos, kind, piece in edits:
        lines = text.split("\n")
        i = pos % len(lines)
        if kind == "delete-line":
            del lines[i]
        elif kind == "duplicate-line":
            lines.insert(i, lines[i])
        elif kind == "newline":
            lines.insert(i, "")
        text = "\n".join(lines)
        at = pos % (len(text) + 1)
        if kind == "insert":
            text = text[:at] + piece + text[at:]
        elif kind == "delete-char":
            text = text[:at] + text[at + 1:]
        assert _outcome(parser.parse, text) == _outcome(parse_model, text)
        _same_index(index.build(text, parser._lines), build_index(text))


CUT_PIECES = ["\n", "role ", "goal X", "/*", "*/", "@a(1)\n", "  ", "trigger ", "x", "\n\n",
              "// c\n", "@", "", "}\n"]


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(range(len(TEXTS))),
       st.lists(st.tuples(st.integers(0, 10**6), st.sampled_from([0, 0, 1, 3, 10, 40]),
                          st.sampled_from(CUT_PIECES)), min_size=1, max_size=6))
def test_recut_equals_a_whole_cut(which: int, edits: list[tuple[int, int, str]]) -> None:
    """The cut re-made around an edit (Split.recut) is the whole text's cut, offsets
    included, over chains of edits: comments opened and closed, annotations, declarations
    made and unmade at any character."""
    text = TEXTS[which]
    chunks = _split_chunks(text)
    assert chunks is not None
    cut: Split | None = Split(text, chunks)
    for pos, width, piece in edits:
        at = pos % (len(text) + 1)
        text = text[:at] + piece + text[at + width:]
        want = _split_chunks(text)
        if cut is None:         # nothing to cut from: the parser cuts the whole text
            cut = Split(text, want) if want is not None else None
            continue
        got = cut.recut(text)
        assert (got.chunks if got is not None else None) == want
        if got is not None:
            assert got.offsets == Split(text, got.chunks).offsets
        cut = got


def test_opening_a_comment_recuts_every_piece_after_it() -> None:
    """Opening a block comment changes every cut after it: a recut that skipped the
    convergence check would keep the old pieces (checked by hand: this test fails)."""
    text = TEXTS[-1] + "role R { achieves A }\ntrigger u(k) : A -> A\n"
    chunks = _split_chunks(text)
    assert chunks is not None
    at = text.index("role R")
    edited = text[:at] + "/*\n" + text[at:]
    got = Split(text, chunks).recut(edited)
    assert got is not None and got.chunks == _split_chunks(edited)
    assert not any(c.startswith("trigger u") for _, c in got.chunks)


LEAF = re.compile(r"^([ \t]+goal [A-Za-z_]\w*)(\([^()\n]*\))?([ \t]*(//[^\n]*)?)$", re.M)
PARAM = st.sampled_from(["k", "mission", "spot", "area", "task", "x : int", "d : number",
                         "d : number in [0, 5]", 'kind in {"a", "b"}', "b : bool", "k k",
                         "if", "", " k ,  j "])


def _leaf_edit(text: str, pick: int, params: list[str], comment: bool) -> str:
    spots = list(LEAF.finditer(text))
    if not spots:
        return text
    m = spots[pick % len(spots)]
    args = f"({', '.join(params)})" if params else ""
    return text[:m.start()] + m.group(1) + args + (" // note" if comment else "") + \
        text[m.end():]


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(range(len(TEXTS))),
       st.lists(st.tuples(st.integers(0, 10**6), st.lists(PARAM, max_size=3), st.booleans()),
                min_size=1, max_size=5))
def test_a_patched_leaf_line_equals_a_whole_parse(
        which: int, edits: list[tuple[int, list[str], bool]]) -> None:
    """Leaf goal lines edited in place (parameters, types, domains, comments; some do not
    parse): the patch (IncrementalParser._patch) or the ordinary path gives parse_model's
    outcome, and the symbol index gives build_index's."""
    from gmodsctl.parse.symbols import IncrementalIndex, build_index

    parser, index = IncrementalParser(), IncrementalIndex()
    text = TEXTS[which]
    parser.parse(text)
    first = index.build(text, parser._lines)     # the parser's pieces as read
    if first is not None:
        first.same(first.occurrences[0])       # the by-name tables exist: patched too
    for pick, params, comment in edits:
        text = _leaf_edit(text, pick, params, comment)
        assert _outcome(parser.parse, text) == _outcome(parse_model, text)
        _same_index(index.build(text, parser._lines), build_index(text))


def test_a_leaf_line_edit_is_patched() -> None:
    """The edit the language-server benchmark makes takes the patch, and its model equals
    a whole parse's (spans included)."""
    text = next(t for t in TEXTS if "goal ReviewPaper(paper, type" in t)
    parser = IncrementalParser()
    parser.parse(text)
    edited = text.replace("goal ReviewPaper(paper, type", "goal ReviewPaper(paper, kind")
    assert parser._patch(edited) is not None
    parser2 = IncrementalParser()
    parser2.parse(text)
    assert _outcome(parser2.parse, edited) == _outcome(parse_model, edited)
    assert _outcome(parser.parse, text) == _outcome(parse_model, text)   # and back


def test_a_syntax_error_is_found_from_its_piece(monkeypatch: pytest.MonkeyPatch) -> None:
    """Typing a declaration at 10,000 goals: the error of a piece that does not read is
    found by lark from that piece on (``_tail_failure``), not over the whole text, and
    is the CLI's; an unclosed brace later in the file is named as the CLI names it; the
    next good version is read against the last good one (nothing else read again)."""
    import sys

    from gmodsctl.parse import fast, lark_build

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from lint_scale import generate  # type: ignore[import-not-found]

    text = generate(400)
    parser = IncrementalParser()
    parser.parse(text)
    at = text.index("role Worker0 ")
    broken = [text[:at] + "trigger go(spot) : Lead0 ->\n" + text[at:],
              text[:at] + "trigger go(spot :\n" + text[at:],
              text.replace("    }\n", "", 1)]                 # an unclosed brace
    expected = [_outcome(parse_model, b) for b in broken]
    whole = lark_build.parse_statements

    def refuse(t: str) -> object:
        raise AssertionError("the whole text went to lark")

    monkeypatch.setattr(lark_build, "parse_statements", refuse)
    for b, want in zip(broken[:2], expected[:2], strict=True):
        assert _outcome(parser.parse, b) == want
    monkeypatch.setattr(lark_build, "parse_statements", whole)
    assert _outcome(parser.parse, broken[2]) == expected[2]
    reads: list[str] = []
    real = fast.read_with_symbols

    def counting(c: str, *a: object) -> object:
        reads.append(c)
        return real(c, *a)  # type: ignore[arg-type]

    monkeypatch.setattr(fast, "read_with_symbols", counting)
    good = text[:at] + "trigger go(spot) : Lead0 -> Task0_1\n" + text[at:]
    assert _outcome(parser.parse, good) == _outcome(parse_model, good)
    assert reads == ["trigger go(spot) : Lead0 -> Task0_1\n"]


TYPED = "goal NewGoal(key in {\"a\"}, other) and {"


def _tree_middle(text: str) -> int | None:
    """The offset of the line after a goal line in the middle of a goal tree."""
    lines = text.split("\n")
    inside = [i for i, ln in enumerate(lines) if ln.startswith("    ") and
              ln.lstrip().startswith("goal ")]
    if len(inside) < 2:
        return None
    at = inside[len(inside) // 2] + 1
    return sum(len(ln) + 1 for ln in lines[:at])


@pytest.mark.parametrize("which", range(len(TEXTS)))
def test_typing_a_goal_line_in_a_tree_reports_the_clis_errors(which: int) -> None:
    """A goal line typed key by key in the middle of a goal tree (most versions do not
    parse: the line reader gives up on the line and lark reads it with the goals open
    there, ``gmods._blanked``), then a stray brace: every version's outcome is
    parse_model's, message, span and hint."""
    text = TEXTS[which]
    at = _tree_middle(text)
    if at is None:
        pytest.skip("no goal tree with nested goals")
    parser = IncrementalParser()
    parser.parse(text)
    indent = "        "
    versions = [text[:at] + indent + TYPED[:k] + "\n" + text[at:]
                for k in range(0, len(TYPED) + 1, 3)]
    versions += [text[:at] + indent + "}\n" + text[at:], text[:at] + "#\n" + text[at:],
                 text[:at] + indent + "goal X(a\n" + text[at:], text]
    for v in versions:
        assert _outcome(parser.parse, v) == _outcome(parse_model, v), v[at:at + 60]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(EDIT, st.booleans()), min_size=2, max_size=8))
def test_an_index_built_for_some_versions_only(edits: list[tuple[tuple[int, int, str, str],
                                                                 bool]]) -> None:
    """The language server builds the index only for the versions a request asks about:
    it is compared with the last version it was built for, the parser with its last
    version. Random edits, the index built for a random subset of them: each index
    equals a fresh one (a piece whose inner lines were given other read lines by the
    versions between is not taken again)."""
    from gmodsctl.parse.symbols import IncrementalIndex, build_index

    parser, index = IncrementalParser(), IncrementalIndex()
    text = TEXTS[edits[0][0][0]]
    parser.parse(text)
    index.build(text, parser._lines)
    for (_, pos, kind, piece), build in edits:
        lines = text.split("\n")
        i = pos % len(lines)
        if kind == "delete-line":
            del lines[i]
        elif kind == "duplicate-line":
            lines.insert(i, lines[i])
        elif kind == "newline":
            lines.insert(i, "")
        text = "\n".join(lines)
        at = pos % (len(text) + 1)
        if kind == "insert":
            text = text[:at] + piece + text[at:]
        elif kind == "delete-char":
            text = text[:at] + text[at + 1:]
        got = _outcome(parser.parse, text)
        if build and not (isinstance(got, tuple) and got[0] == "error"):
            _same_index(index.build(text, parser._lines), build_index(text))


@pytest.mark.parametrize("which", range(len(TEXTS)))
def test_a_goal_typed_with_no_request_between_then_undone(which: int) -> None:
    """The benchmark's case: a goal line typed key by key in a tree with no request (no
    index) between the keystrokes, then undone; the index built before and after. The
    typed line was read in place of the line below it, which took its read line: the
    tree's first and last read lines are as the index last saw them, an inner one is
    not (before the fix: occurrences left at read lines, an LSP position beyond 2^31)."""
    from gmodsctl.parse.symbols import IncrementalIndex, build_index

    text = TEXTS[which]
    at = _tree_middle(text)
    if at is None:
        pytest.skip("no goal tree with nested goals")
    parser, index = IncrementalParser(), IncrementalIndex()
    parser.parse(text)
    index.build(text, parser._lines)
    typed = "        goal Added(mission)"
    for k in range(len(typed) + 1):
        _outcome(parser.parse, text[:at] + typed[:k] + "\n" + text[at:])
    parser.parse(text)
    got = index.build(text, parser._lines)
    _same_index(got, build_index(text))
    assert got is not None and all(o.span.line < 2 ** 31 for o in got.occurrences)


def test_an_error_after_a_comment_below_a_leaf_is_the_whole_parses() -> None:
    """Found by the property above: the line reader gives up on ``26)``; the goal line
    before it, above a comment, may still take a body (``(``, ``and``, ``or``, ``{``), so
    the lines lark is given to find the error must keep it (the comment is skipped)."""
    base = ("model m\ngoal Root and {\n    goal A\n    goal B\n    // a note, issue\n"
            "    goal C\n}\n")
    parser = IncrementalParser()
    parser.parse(base)
    bad = base.replace("issue\n", "issue\n 26)\n")
    got, whole = _outcome(parser.parse, bad), _outcome(parse_model, bad)
    assert isinstance(whole, tuple) and "'('" in whole[1]
    assert got == whole


ONE_LINE = ("model m\ncapability work, move\ngoal Root(mission) and {\n    goal A(mission)\n"
            "    goal B(mission, spot)\n}\ntrigger go(spot) : A -> B\n"
            "role R { achieves A requires work goodness = agent.work }\n"
            "role S { achieves B, A requires move }\n")


@pytest.mark.parametrize(("old", "new", "spliced"), [
    ("achieves A requires work", "achieves B requires work", True),     # a role's goal
    ("achieves A requires work", "achieves Aa requires work", True),    # a typo: unknown
    ("goodness = agent.work", "goodness = agent.move * 2", True),
    ("trigger go(spot) : A -> B", "trigger go(spot) : B -> A", True),
    ("capability work, move", "capability work, move2", False),   # defines another name
    ("role R {", "role Q {", True),    # (no reference resolves against a role)
    ("trigger go(spot)", "trigger went(spot)", True),    # (nor against an event)
    ("achieves B, A requires move", "achieves B, A\n    requires move", False),   # two lines
])
def test_a_one_line_piece_edited_in_place_is_spliced(
        old: str, new: str, spliced: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """The symbol index of an edit inside one one-line declaration that defines what it
    did: that piece alone is read and resolved, every other piece kept (no join over
    all of them, which is what made the first request after a role edit cost 20-40 ms at
    10,000 goals), and the index equals the whole text's."""
    from gmodsctl.parse.symbols import IncrementalIndex, build_index

    parser, index = IncrementalParser(), IncrementalIndex()
    parser.parse(ONE_LINE)
    first = index.build(ONE_LINE, parser._lines)
    assert first is not None
    text = ONE_LINE.replace(old, new)
    assert text != ONE_LINE
    parser.parse(text)
    joined: list[int] = []
    real_join = IncrementalIndex._join

    def join(self: IncrementalIndex, *a: object, **k: object) -> object:
        joined.append(1)
        return real_join(self, *a, **k)  # type: ignore[arg-type]

    monkeypatch.setattr(IncrementalIndex, "_join", join)
    got = index.build(text, parser._lines)
    assert (not joined) == spliced
    _same_index(got, build_index(text))
    back = index.build(ONE_LINE, parser._lines) if parser.parse(ONE_LINE) else None
    _same_index(back, build_index(ONE_LINE))       # and the edit undone


@pytest.mark.parametrize(("old", "new", "patched"), [
    ("achieves A requires work", "achieves B requires work", True),
    ("goodness = agent.work", "goodness = agent.move * 2", True),
    ("trigger go(spot) : A -> B", "trigger go(spot) : B -> A", True),
    ("capability work, move", "capability work, moved", True),
    ("capability work, move", "capability work", False),    # another number of items
    ("role R {", "rolex R {", False),                        # no longer a declaration
    ("achieves B, A requires move", "achieves B, A\n    requires move", False),
])
def test_a_one_line_declaration_edited_in_place_is_patched(
        old: str, new: str, patched: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """The parser's version of an edit inside one one-line declaration outside the tree:
    that piece read alone and its items replaced in the last model (no piece of the
    rest looked up, no model assembled), equal to a whole parse, spans and the checks'
    diagnostics included."""
    parser = IncrementalParser()
    parser.parse(ONE_LINE)
    text = ONE_LINE.replace(old, new)
    assert text != ONE_LINE
    read: list[int] = []
    real = IncrementalParser._parse

    def whole(self: IncrementalParser, t: str) -> object:
        read.append(1)
        return real(self, t)

    monkeypatch.setattr(IncrementalParser, "_parse", whole)
    assert _outcome(parser.parse, text) == _outcome(parse_model, text)
    assert (not read) == patched
    moved = text.replace("model m\n", "model m\n\n")    # every piece kept, read lines too
    assert _outcome(parser.parse, moved) == _outcome(parse_model, moved)
    assert _outcome(parser.parse, ONE_LINE) == _outcome(parse_model, ONE_LINE)
