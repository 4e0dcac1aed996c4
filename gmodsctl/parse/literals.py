"""Literals as the grammar's callbacks and the fast readers read them (no lark here: a
model the fast reader reads whole never imports it)."""

from __future__ import annotations

import json
import math
from typing import Any

from gmodsctl import _regex
from gmodsctl.model.span import Span
from gmodsctl.parse.errors import ParseFailure


def _where(tok: Any) -> Span:
    """A lark token's span (a plain string has none: the first character)."""
    line = getattr(tok, "line", None)
    if line is None:
        return Span(1, 1, 1, 2)
    return Span(line or 0, tok.column or 0, tok.end_line or 0, tok.end_column or 0)


def unquote(tok: str) -> str:
    """A string literal's value; escapes as in JSON."""
    if "\\" not in tok:
        return tok[1:-1]  # no escapes: the text between the quotes (json.loads agrees)
    try:
        value = json.loads(tok)
    except json.JSONDecodeError:
        value = tok[1:-1]
    text = str(value)
    if _SURROGATE.search(text):
        # "\ud800" alone is no character: it cannot be printed or saved (issue 28)
        span = _where(tok)
        raise ParseFailure("the string escapes a lone surrogate (\\ud800-\\udfff without "
                           "its pair), which is no character", span,
                           "write the character itself, or a \\u escape of a whole "
                           "surrogate pair")
    return text


_SURROGATE = _regex.compile("[\ud800-\udfff]")


def number(tok: str) -> float:
    """A numeric literal; one outside IEEE double (``1e999``) is a syntax error, not inf."""
    value = float(tok)
    if not math.isfinite(value):
        span = _where(tok)
        raise ParseFailure(f"the number {tok} is outside the range of IEEE doubles "
                           "(about ±1.8e308)", span, "write a smaller number")
    return value
