"""``segments`` takes code up to the next quote or slash at once: the pieces are the
character scanner's (the definition below), for lines of quotes, escapes, slashes and
stars, in and out of a block comment."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.parse.lexical import flush, segments


def _scanned(line: str, in_block: bool) -> tuple[list[tuple[str, str]], bool]:
    out: list[tuple[str, str]] = []
    i, n = 0, len(line)
    code = ""
    while i < n:
        if in_block:
            j = line.find("*/", i)
            if j < 0:
                out.append(("comment", line[i:]))
                return flush(out, code), True
            out.append(("comment", line[i:j + 2]))
            i, in_block = j + 2, False
            continue
        ch = line[i]
        if ch == '"':
            j = i + 1
            while j < n and line[j] != '"':
                j += 2 if line[j] == "\\" else 1
            out = flush(out, code)
            code = ""
            out.append(("string", line[i:j + 1]))
            i = j + 1
            continue
        if line.startswith("//", i):
            out = flush(out, code)
            code = ""
            out.append(("comment", line[i:]))
            return out, False
        if line.startswith("/*", i):
            out = flush(out, code)
            code = ""
            in_block = True
            continue
        code += ch
        i += 1
    return flush(out, code), in_block


@settings(max_examples=1500, deadline=None)
@given(st.text(alphabet='ab /*"\\\t', max_size=30), st.booleans())
def test_segments_are_the_character_scanners(line: str, in_block: bool) -> None:
    assert segments(line, in_block) == _scanned(line, in_block)


def test_a_line_of_code_is_one_piece() -> None:
    assert segments("goal A(k) and { // x", False) == \
        ([("code", "goal A(k) and { "), ("comment", "// x")], False)
    assert segments('a / b "c/d" /* e', False) == \
        ([("code", "a / b "), ("string", '"c/d"'), ("code", " "), ("comment", "/* e")], True)
