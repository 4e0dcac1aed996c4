"""Turning lark's exceptions into one diagnostic in words, not token names."""

from __future__ import annotations

from typing import TYPE_CHECKING

from gmodsctl import _regex
from gmodsctl.model.span import Span

if TYPE_CHECKING:      # lark is imported only when a text needs the grammar
    from lark import Lark
    from lark.exceptions import UnexpectedInput

_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "INT": "an integer",
    "STRING": 'a string in double quotes',
    "ESCAPED_STRING": "a string in double quotes",
    "ARROW": "'->' or '-x'",
    "ATTR_KIND": "'quality', 'quantity' or 'unbounded'",
    "ATTR_BETTER": "'higher' or 'lower'",
    "$END": "end of file",
    "VALUE": "a value (string or number)",
    "OP": "an operation",
    "_NL": "end of line",
    "NL": "end of line",
    "INSTANCE": "an instance like Goal[1]",
}


class ParseFailure(Exception):
    """A syntax error with a span and a message in words."""

    def __init__(self, message: str, span: Span, hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.span = span
        self.hint = hint


class TooDeep(ParseFailure):
    """Input nested deeper than the limits: reported as ``nesting``, not ``syntax``."""


class LimitExceeded(ParseFailure):
    """A declaration beyond a documented size limit: reported as ``limit``."""


def describe_terminal(parser: Lark, name: str) -> str:
    if name in _WORDS:
        return _WORDS[name]
    try:
        term = parser.get_terminal(name)
    except KeyError:
        return name.lower()
    pattern = term.pattern
    if pattern.type == "str":
        return f"'{pattern.value}'"
    return name.lower()


def _expected_words(parser: Lark, names: set[str] | frozenset[str]) -> str:
    words = sorted({describe_terminal(parser, n) for n in names if not n.startswith("__IGNORE")})
    # Keywords and punctuation first, names and literals last, to read naturally.
    words.sort(key=lambda w: (not w.startswith("'"), w))
    if len(words) > 8:
        words = words[:8] + ["..."]
    if not words:
        return "nothing more"
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def failure_from_lark(parser: Lark, err: UnexpectedInput, text: str,
                      whole: str | None = None) -> ParseFailure:
    """The error in words. ``text``: what was parsed (positions are in it); ``whole``:
    the file, when that was a part of it (an unclosed brace is looked for in all of it,
    as a whole-text parse does)."""
    from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken

    line = getattr(err, "line", 1) or 1
    col = getattr(err, "column", 1) or 1
    if isinstance(err, UnexpectedToken):
        tok = err.token
        if tok.type == "$END":
            line, col = _end_position(text)
            found = "end of file"
            span = Span(line, col, line, col + 1)
        else:
            found = _WORDS.get(tok.type, f"'{tok.value}'") if tok.type in ("_NL", "NL") \
                else f"'{tok.value}'"
            span = Span(tok.line or line, tok.column or col,
                        tok.end_line or line, tok.end_column or col + 1)
        expected = _expected_words(parser, err.accepts or err.expected)
        if "'}'" in expected:
            opened = unclosed_brace(whole if whole is not None else text)
            if opened is not None:
                ol, oc, what = opened
                return ParseFailure(
                    f"{what} opened at line {ol} is never closed: found {found} at line "
                    f"{span.line}", Span(ol, oc, ol, oc + 1),
                    f"add '}}' before line {span.line}")
        return ParseFailure(f"unexpected {found}; expected {expected}", span)
    if isinstance(err, UnexpectedCharacters):
        pos = err.pos_in_stream if err.pos_in_stream is not None else -1
        ch = text[pos] if 0 <= pos < len(text) else "?"
        expected = _expected_words(parser, err.allowed or set())
        what = "unterminated string" if ch == '"' else f"unexpected character {ch!r}"
        return ParseFailure(f"{what}; expected {expected}", Span(line, col, line, col + 1))
    if isinstance(err, UnexpectedEOF):
        line, col = _end_position(text)
        expected = _expected_words(parser, set(err.expected))
        return ParseFailure(f"unexpected end of file; expected {expected}",
                            Span(line, col, line, col + 1))
    return ParseFailure(str(err), Span(line, col, line, col + 1))


_BRACE = _regex.compile(r"[{}]")


def unclosed_brace(text: str) -> tuple[int, int, str] | None:
    """A '{' the whole file leaves open, by indentation: a '}' closes the innermost open
    brace whose line is indented as the '}' is (else the innermost), so the block a '}'
    skipped is the one never closed. (line, column, what), or None when every brace is
    closed (the error is then something else)."""
    from gmodsctl.parse.lexical import segments

    stack: list[tuple[int, int, int, str]] = []   # (line, col, indent, line text)
    unclosed: list[tuple[int, int, int, str]] = []
    in_block = False
    for n, raw in enumerate(text.split("\n"), start=1):
        if not in_block and "{" not in raw and "}" not in raw and "/*" not in raw:
            continue            # nothing to open, close or comment out
        indent = len(raw) - len(raw.lstrip(" \t"))
        if not in_block and '"' not in raw and "/" not in raw:
            segs: list[tuple[str, str]] = [("code", raw)]     # (all of it code)
        else:
            segs, in_block = segments(raw, in_block)
        col = 0
        for kind, piece in segs:
            if kind == "code":
                for m in _BRACE.finditer(piece):
                    i, ch = m.start(), m.group()
                    if ch == "{":
                        stack.append((n, col + i + 1, indent, raw.strip()))
                    elif ch == "}" and stack:
                        match = next((k for k in range(len(stack) - 1, -1, -1)
                                      if stack[k][2] == indent), len(stack) - 1)
                        unclosed += stack[match + 1:]
                        del stack[match:]
            col += len(piece)
    left = unclosed or stack
    if not left:
        return None
    line, c, _, src = left[-1]
    head = src.split("{")[0].strip()
    return line, c, f"the '{{' of `{head}`" if head else "a '{'"


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    line = stripped.count("\n") + 1
    col = len(stripped) - (stripped.rfind("\n") + 1) + 1
    return line, col
