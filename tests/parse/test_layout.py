"""Read lines (gmodsctl/model/lines.py, gmodsctl/parse/layout.py): after any edit every
line has one, strictly increasing and never a text line; lines the edit did not touch
keep theirs; when the room between two lines runs out it is shared out again; and the
language server's diagnostics (spans, fixes, a line a message names) are what ``check``
says of the new text, however often lines were added at one place."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.check.checkers import RuleCache
from gmodsctl.check.lint import lint_text
from gmodsctl.model.lines import VIRTUAL, LineMap, line_map
from gmodsctl.parse import gmods, layout, parse_model
from gmodsctl.parse.gmods import IncrementalParser, text_lines
from gmodsctl.parse.symbols import IncrementalIndex, build_index
from tests.conftest import ROOT, model_texts

IED = (ROOT / "specs" / "ied.gmods").read_text()
TEXTS = model_texts()


def _fresh(text: str) -> list[int]:
    return [VIRTUAL + (i + 1) * 2**24 for i in range(text.count("\n") + 1)]


LINES = st.lists(st.sampled_from(["a", "b", "", "goal X", "}"]), min_size=1, max_size=12)


@settings(max_examples=200, deadline=None)
@given(LINES, LINES, st.integers(0, 20), st.integers(0, 20))
def test_read_lines_increase_and_untouched_lines_keep_theirs(
        before: list[str], added: list[str], at: int, cut: int) -> None:
    old = "\n".join(before)
    rows = old.split("\n")
    at %= len(rows) + 1
    cut = min(cut % 3, len(rows) - at)
    new = "\n".join(rows[:at] + added + rows[at + cut:])
    reads = _fresh(old)
    got, d0, d1, _ = layout.row_layout(old, new, reads)
    assert len(got) == new.count("\n") + 1
    assert all(a < b for a, b in zip(got, got[1:], strict=False))
    assert got[0] >= VIRTUAL
    assert d0 == d1 == 0                       # the room was enough: nothing shared out
    p = 0       # lines wholly before the first change keep their read lines
    while p < min(len(rows), len(new.split("\n"))) - 1 and rows[p] == new.split("\n")[p]:
        assert got[p] == reads[p]
        p += 1
    lm = LineMap(got)
    assert [lm.line(r) for r in got] == list(range(1, len(got) + 1))
    assert [lm.read_line(n) for n in range(1, len(got) + 1)] == got


def test_the_room_is_shared_out_again_when_it_runs_out() -> None:
    old = "a\nb\nc\nd\ne"
    reads = [VIRTUAL, VIRTUAL + 1, VIRTUAL + 2, VIRTUAL + 3, VIRTUAL + 4]   # no room
    new = "a\nb\nx\nc\nd\ne"
    got, d0, d1, blank = layout.row_layout(old, new, reads)
    assert not blank
    assert all(a < b for a, b in zip(got, got[1:], strict=False))
    assert d0 <= 2 < d1                    # the window holds the added line
    assert got[:d0] == reads[:d0]
    assert got[d1:] == reads[d1 - 1:] if d1 < len(got) else True
    spaced = [b - a for a, b in zip(got[d0:d1], got[d0 + 1:d1], strict=False)]
    assert all(g >= layout.DENSITY // 2 for g in spaced)


def _diagnostics(found: list[Any]) -> list[Any]:
    return [(d.code, d.severity, d.span, d.message, d.hint, d.fixes) for d in found]


def _edits(text: str, seed: int) -> list[str]:
    """Lines added and removed at the top, in the middle and near the end, and a
    duplicate declaration (its message names the first one's line)."""
    lines = text.split("\n")
    n = len(lines)
    out = []
    for at in (1, n // 2, max(n - 2, 1)):
        lines = lines[:at] + ["", "// a comment"] + lines[at:]
        out.append("\n".join(lines))
    dup = next((ln for ln in lines if ln.startswith("goal ") and "{" not in ln), None)
    if dup is not None:
        lines = [*lines, dup]
        out.append("\n".join(lines))
        lines = lines[:2] + [""] * (1 + seed % 3) + lines[2:]
        out.append("\n".join(lines))
    out.append(text)
    return out


@pytest.mark.parametrize("which", range(0, len(TEXTS), 3))
def test_the_servers_diagnostics_are_checks_after_lines_move(which: int) -> None:
    text = TEXTS[which]
    parser, rules = IncrementalParser(), RuleCache()
    lint_text(text, "m.gmods", None, parser.parse, rules)
    for new in _edits(text, which):
        got = lint_text(new, "m.gmods", None, parser.parse, rules)
        assert _diagnostics(got.diagnostics) == \
            _diagnostics(lint_text(new, "m.gmods").diagnostics)


def test_a_duplicate_names_the_first_ones_line_where_it_now_stands() -> None:
    text = "model m\ngoal A(k) and {\n    goal B(k)\n}\ngoal B(k)\n"
    parser, rules = IncrementalParser(), RuleCache()
    lint_text(text, "m.gmods", None, parser.parse, rules)
    moved = "model m\n\n\n" + text.split("\n", 1)[1]
    got = lint_text(moved, "m.gmods", None, parser.parse, rules).diagnostics
    dup = [d for d in got if d.code == "duplicate"]
    assert dup and "first at line 5)" in dup[0].message and dup[0].span.line == 7


def test_typing_many_lines_at_one_place_stays_a_fresh_read(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Little room (the layout's spacing made tiny): lines typed one above the other in
    a goal tree and between declarations run it out again and again; each version's
    model (spans included), diagnostics and index are a fresh read's."""
    monkeypatch.setattr(gmods, "GAP", 4)
    monkeypatch.setattr(layout, "GAP", 4)
    monkeypatch.setattr(layout, "STEP", 2)
    parser, rules, index = IncrementalParser(), RuleCache(), IncrementalIndex()
    text = IED
    lint_text(text, "m.gmods", None, parser.parse, rules)
    rows = text.split("\n")
    tree = next(i for i, ln in enumerate(rows) if ln.startswith("        goal "))
    top = next(i for i, ln in enumerate(rows) if ln.startswith("trigger "))
    spread = 0
    real = layout._spread

    def counting(*args: Any) -> Any:
        nonlocal spread
        spread += 1
        return real(*args)

    monkeypatch.setattr(layout, "_spread", counting)
    for k in range(14):
        at = tree if k % 2 == 0 else top
        rows = rows[:at] + [f"        goal Extra{k}(k)" if at == tree else "// typed"] + \
            rows[at:]
        if at == tree:
            top += 1
        text = "\n".join(rows)
        got = lint_text(text, "m.gmods", None, parser.parse, rules)
        fresh = lint_text(text, "m.gmods")
        assert _diagnostics(got.diagnostics) == _diagnostics(fresh.diagnostics), k
        lm = line_map(got.model)
        assert lm is not None and all(a < b for a, b in zip(lm.reads, lm.reads[1:],
                                                              strict=False))
        assert got.model is not None
        assert text_lines(got.model).goals == parse_model(text).goals
        assert [g.span for g in text_lines(got.model).goals] == \
            [g.span for g in parse_model(text).goals]
        assert index.build(text, line_map(got.model)) == build_index(text)
    assert spread >= 2           # the room ran out, and was shared out again


def test_a_message_names_text_lines_only_for_read_lines() -> None:
    lm = LineMap([VIRTUAL + 10, VIRTUAL + 20, VIRTUAL + 21])
    assert lm.text(f"first at line {VIRTUAL + 20}") == "first at line 2"
    assert lm.text(f"lines {VIRTUAL + 21} and 7") == "lines 3 and 7"
    assert lm.text("first at line 12") == "first at line 12"
    assert lm.text("line 1234567890") == "line 1234567890"    # below VIRTUAL: a text line
    assert lm.text(f"line {VIRTUAL + 15}") == f"line {VIRTUAL + 15}"   # not a read line
    assert lm.line(0) == 0 and lm.line(3) == 3
