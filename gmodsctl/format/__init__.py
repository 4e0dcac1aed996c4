"""``gmodsctl fmt``: the canonical layout of a model or trace file, keeping every comment
and the author's order of declarations.

It changes only whitespace at the start and end of lines, never inside a string or a
comment, so the parsed model is the same (property-tested): blocks are indented four
spaces per open brace, one blank line at most between declarations, no trailing spaces,
one final newline. Spacing inside a line is the author's: aligned columns stay aligned
(docs/cli.md). The result is a fixpoint: formatting it again changes nothing
(property-tested).
"""

from __future__ import annotations

from gmodsctl.parse.lexical import segments as _segments

INDENT = "    "
_ENDS = ("=", ":", ",", "=>", "(", "+", "-", "*", "/", "?", "[")
_END_WORDS = ("and", "or", "not", "then", "else", "in", "if", "let")
_STARTS = ("in ", "else", "then", "and ", "or ", "=>", "+", "-", "*", "/", ")", "?", "]", ",")


def format_model(text: str) -> str:
    """The canonical layout of ``.gmods`` text (see the module docstring)."""
    lines = text.replace("\r\n", "\n").split("\n")
    out: list[str] = []
    depth = 0
    in_block = False
    blank = 0
    prev_code = ""
    for raw in lines:
        started_in_block = in_block
        segs, in_block = _segments(raw, in_block)
        if started_in_block:
            out.append(raw.rstrip())  # inside a block comment: the author's text
            blank = 0
            continue
        body = "".join(_tidy(k, t) for k, t in segs).strip()
        if not body:
            blank += 1
            if blank <= 1 and out:
                out.append("")
            continue
        blank = 0
        code = "".join(t for k, t in segs if k == "code")
        opens, closes = code.count("{"), code.count("}")
        lead = len(code) - len(code.lstrip()) if segs and segs[0][0] == "code" else 0
        leading_closes = len(code[lead:]) - len(code[lead:].lstrip("}"))
        level = max(depth - leading_closes, 0)
        stmt = "".join(t for k, t in segs if k != "comment").strip()  # code and strings
        if stmt and not stmt.startswith("}") and _continues(prev_code, stmt):
            # a statement's continuation line keeps the author's hanging indentation
            # (at least one step deeper than the statement)
            own = raw[:len(raw) - len(raw.lstrip(" \t"))].replace("\t", INDENT)
            floor = INDENT * (level + 1)
            out.append((own if len(own) >= len(floor) else floor) + body)
        else:
            out.append(INDENT * level + body)
        if stmt:
            prev_code = stmt
        depth = max(depth + opens - closes, 0)
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n" if out else ""


def _continues(prev: str, line: str) -> bool:
    """Whether ``line`` continues the statement of the code line before it."""
    if not prev:
        return False
    last_word = prev.split()[-1] if prev.split() else ""
    return prev.endswith(_ENDS) or last_word in _END_WORDS or line.startswith(_STARTS)


def _tidy(kind: str, text: str) -> str:
    """Inside a line everything is kept (the author's alignment); tabs in code become
    spaces."""
    return text.replace("\t", " ") if kind == "code" else text


def format_trace(text: str) -> str:
    """A trace: one operation per line, not indented, no trailing spaces, one blank line
    at most, one final newline."""
    out: list[str] = []
    blank = 0
    for raw in text.replace("\r\n", "\n").split("\n"):
        segs, _ = _segments(raw, False)
        body = "".join(_tidy(k, t) for k, t in segs).strip()
        if not body:
            blank += 1
            if blank <= 1 and out:
                out.append("")
            continue
        blank = 0
        out.append(body)
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n" if out else ""


def format_text(text: str, path: str) -> str:
    return format_trace(text) if path.endswith(".trace") else format_model(text)


__all__ = ["format_model", "format_text", "format_trace"]
