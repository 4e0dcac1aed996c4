"""`re.compile` with the package's patterns compiled ahead, for start-up time (issue 24,
target 2).

`re.compile` parses a pattern and generates its matching program each time a process
starts: 0.1-0.7 ms a pattern here, about 10 ms of a start-only `run` for the 30 patterns
of the readers. The program depends only on the pattern, its flags and the interpreter,
so `scripts/gen_regex_code.py` writes the program of every pattern the package compiles
at import into `gmodsctl/_regex_code.py`, and :func:`compile` hands it to the regular
expression engine (`_sre.compile`, what `re.compile` ends with) instead of compiling the
pattern again. The result is the same pattern object: `tests/test_regex.py` compares each
with `re.compile`'s (a pattern's `==` compares its flags, its text and its program).

The module is source shipped in the package, not a cache. A pattern that is not in it is
compiled by `re.compile`, and so is every pattern on an interpreter other than the one it
was generated with (the engine's MAGIC number and Python's version both recorded), or
with GMODSCTL_REGEX_COMPILE=1.
"""

from __future__ import annotations

import os
import re
import sys
from typing import Any, AnyStr

_RECORD: set[tuple[Any, int]] | None = None   # the generator's (scripts/gen_regex_code.py)


def _code() -> tuple[Any, dict[tuple[Any, int], tuple[Any, ...]]] | None:
    """(the engine, the shipped programs), or None where they do not apply."""
    if os.environ.get("GMODSCTL_REGEX_COMPILE"):
        return None
    try:
        import importlib

        from gmodsctl import _regex_code
        _sre = importlib.import_module("_sre")    # CPython's engine (no stubs)
    except ImportError:      # before the generator first ran, or no CPython engine
        return None
    if _regex_code.ENGINE != (getattr(_sre, "MAGIC", None), tuple(sys.version_info[:2])):
        return None
    return _sre, _regex_code.CODE


_CODE = _code()


def compile(pattern: AnyStr, flags: int = 0) -> re.Pattern[AnyStr]:  # noqa: A001 - re's name
    """`re.compile(pattern, flags)`, from the shipped program when there is one."""
    key = (pattern, int(flags))
    if _RECORD is not None:
        _RECORD.add(key)
    if _CODE is not None:
        got = _CODE[1].get(key)
        if got is not None:
            final_flags, program, groups, groupindex, indexgroup = got
            compiled: re.Pattern[AnyStr] = _CODE[0].compile(
                pattern, final_flags, list(program), groups, dict(groupindex), indexgroup)
            return compiled
    return re.compile(pattern, flags)


def program(pattern: Any, flags: int) -> tuple[Any, ...]:
    """What `re.compile` hands the engine for ``pattern`` (CPython 3.11's
    `re._compiler.compile`): the generator writes it, the tests compare with it."""
    from re import _compiler, _parser  # type: ignore[attr-defined]

    parsed = _parser.parse(pattern, flags)
    code = _compiler._code(parsed, flags)
    groupindex = parsed.state.groupdict
    indexgroup: list[str | None] = [None] * parsed.state.groups
    for k, i in groupindex.items():
        indexgroup[i] = k
    return (flags | parsed.state.flags, tuple(map(int, code)), parsed.state.groups - 1,
            tuple(sorted(groupindex.items())), tuple(indexgroup))
