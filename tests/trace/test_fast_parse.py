"""The trace reader's fast path (plain lines of the hot operations, no parse tree) gives
exactly what the grammar gives - the same operations, lines and texts - or leaves the
trace to the grammar; and errors are always the grammar's."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.parse.errors import ParseFailure
from gmodsctl.trace import ops as T
from gmodsctl.trace import parse as P
from tests.conftest import ROOT


def both(text: str) -> tuple[object, object]:
    def run(fn: object) -> object:
        try:
            t = fn(text, "t.trace")  # type: ignore[operator]
            return [(type(o).__name__, o, o.line, T.source_text(o)) for o in t.ops]
        except ParseFailure as err:
            return ("error", str(err))
    return run(P.parse_trace), run(P._parse_with_grammar)


@pytest.mark.parametrize("path", sorted(ROOT.glob("examples/*/*.trace")), ids=str)
def test_example_traces(path: object) -> None:
    text = path.read_text(encoding="utf-8")  # type: ignore[attr-defined]
    fast, slow = both(text)
    assert fast == slow


WORDS = st.sampled_from(["event", "modify", "achieve", "fail", "start", "model", "semantics",
                         "by", "to", "e", "k", "j", "A[1]", "B[22]", "Goal_x[3]", "=", ",",
                         "(", ")", '"v"', '"a b"', '"q\\"x"', "-1.5e3", "12", "x", "is",
                         "//", "corrected", "\t", " ", "  ", '"m.gmods"', "remove", "[1]"])


@settings(max_examples=400, deadline=None)
@given(st.lists(st.lists(WORDS, max_size=9).map(" ".join), min_size=1, max_size=6))
def test_random_lines_agree_with_the_grammar(lines: list[str]) -> None:
    fast, slow = both("\n".join(lines) + "\n")
    assert fast == slow


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["event e(k=\"v\") by A[1]", "modify A[1] k=\"x\"",
                                           "achieve A[1]", "fail A[2]", "start a=1",
                                           'model "m.gmods"']),
                          st.sampled_from(["", " ", "\t", "\r", "\x0c", "\x0b", "\xa0",
                                           " // c", "\u2028"])), min_size=1, max_size=5))
def test_whitespace_and_line_ends_agree(parts: list[tuple[str, str]]) -> None:
    text = "\n".join(line + tail for line, tail in parts) + "\n"
    fast, slow = both(text)
    assert fast == slow
