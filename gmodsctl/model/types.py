"""Typed goal parameters (issue 26): ``distance : number in [0, 100]``, ``count : int in
[1, 10]``, ``flag : bool``, ``level in {"LOW", "HIGH"}``; an untyped key is a string.

Values stay the text they were given (Def. 5.3's L_value; Eqs. 5.6 and 5.7 copy them as
before); a type changes only what is accepted and what an expression reads: a number
for ``number`` and ``int`` keys, a truth value for ``bool`` keys (docs/language.md).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

from gmodsctl import _regex

if TYPE_CHECKING:
    from gmodsctl.model.spec import Param

ParamType = Literal["string", "number", "int", "bool"]
PARAM_TYPES: tuple[ParamType, ...] = ("string", "number", "int", "bool")

_NUMBER = _regex.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
_INT = _regex.compile(r"[+-]?\d+")
BOOLS = {"true": True, "false": False}


def fmt_bound(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


def expected(p: Param) -> str:
    """What a value of ``p`` must be, in words: "a number in [0, 100]"."""
    if p.type == "bool":
        return "true or false"
    if p.type in ("number", "int"):
        what = "a number" if p.type == "number" else "an integer"
        if p.range is not None:
            what += f" in [{fmt_bound(p.range[0])}, {fmt_bound(p.range[1])}]"
        return what
    if p.domain is not None:
        return "one of {" + ", ".join(repr(v) for v in p.domain) + "}"
    return "a string"


def read(p: Param, text: str) -> float | bool | str:
    """The value an expression sees for ``text`` in key ``p``; ValueError (the message
    says what was expected) when ``text`` is not a value of ``p``'s type."""
    if p.type == "string":
        if p.domain is not None and text not in p.domain:
            raise ValueError(f"expected {expected(p)}")
        return text
    if p.type == "bool":
        if text not in BOOLS:
            raise ValueError(f"expected {expected(p)}")
        return BOOLS[text]
    pattern = _INT if p.type == "int" else _NUMBER
    if not isinstance(text, str) or pattern.fullmatch(text.strip()) is None:
        raise ValueError(f"expected {expected(p)}")
    x = float(text)
    if not math.isfinite(x) or (p.range is not None and not p.range[0] <= x <= p.range[1]):
        raise ValueError(f"expected {expected(p)}")
    return x


def problem(p: Param, text: str) -> str | None:
    """Why ``text`` is not a value of ``p``, or None."""
    try:
        read(p, text)
    except ValueError as err:
        return str(err)
    return None


def type_text(p: Param) -> str:
    """The declaration after the key's name, as written canonically."""
    head = "" if p.type == "string" else f" : {p.type}"
    if p.range is not None:
        return f"{head} in [{fmt_bound(p.range[0])}, {fmt_bound(p.range[1])}]"
    return head


def compatible(src: Param, dst: Param) -> bool:
    """Some value of ``src`` is a value of ``dst``: a copy from one key to the other
    (Function 5.11, Eq. 5.7) can succeed. False only when no value fits both."""
    if src.type == "string" and src.domain is None:
        return True
    if src.domain is not None:
        return any(problem(dst, v) is None for v in src.domain)
    if src.type == "bool":
        return any(problem(dst, v) is None for v in ("true", "false"))
    if dst.type == "bool":
        return False
    if dst.type == "string":
        if dst.domain is None:
            return True
        return any(problem(src, v) is None for v in dst.domain)
    lo, hi = (src.range or (-math.inf, math.inf))
    dlo, dhi = (dst.range or (-math.inf, math.inf))
    lo, hi = max(lo, dlo), min(hi, dhi)
    if lo > hi:
        return False
    if "int" in (src.type, dst.type):
        return math.floor(hi) >= math.ceil(lo)
    return True


def describe(p: Param) -> str:
    """How a key is declared, for messages: "number in [0, 50]", "a string"."""
    if p.type == "string":
        return "a string" if p.domain is None else \
            "one of {" + ", ".join(repr(v) for v in p.domain) + "}"
    return p.type + (type_text(p).split(" in ", 1)[1].join((" in ", "")) if p.range else "")
