"""Lexical structure of a line of model text: code, strings and comments. The formatter
and the syntax-error locator both need it (and nothing else of the grammar)."""

from __future__ import annotations

from gmodsctl import _regex

_SPECIAL = _regex.compile(r'["/]')
"""What can start a string or a comment: the code between two of them is taken whole."""


def segments(line: str, in_block: bool) -> tuple[list[tuple[str, str]], bool]:
    """The line as (kind, text) pieces: code, string, comment; and whether a block
    comment is still open at its end. Code runs up to the next quote or slash at once
    (the formatter reads every line of a 30,000-line model)."""
    out: list[tuple[str, str]] = []
    i, n = 0, len(line)
    code = ""
    search = _SPECIAL.search
    while i < n:
        if in_block:
            j = line.find("*/", i)
            if j < 0:
                out.append(("comment", line[i:]))
                return flush(out, code), True
            out.append(("comment", line[i:j + 2]))
            i, in_block = j + 2, False
            continue
        m = search(line, i)
        j = m.start() if m is not None else n
        if j > i:
            code += line[i:j]
            i = j
            if i >= n:
                break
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


def flush(out: list[tuple[str, str]], code: str) -> list[tuple[str, str]]:
    if code:
        out.append(("code", code))
    return out


