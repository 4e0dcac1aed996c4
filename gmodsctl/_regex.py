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

:func:`seed` does the same for the patterns the standard library and click compile while
the command line starts (gettext, platform, json, tokenize, dataclasses: about 25, 3 ms of
every start): it puts their programs in `re`'s own cache, where their `re.compile` looks
first (`gmodsctl/_regex_seeds.py`, written by ``gen_regex_code.py --seeds``).
"""

from __future__ import annotations

import os
import re
import sys
from typing import Any, AnyStr, cast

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


def seed() -> int:
    """Put the shipped programs of the patterns a start of the command line compiles
    outside the package into `re`'s cache (`re._cache`, keyed as `re._compile` keys it),
    so those `re.compile` calls find their pattern instead of compiling it: the same
    pattern object (`tests/test_regex.py`), made from its program. Only where the engine,
    Python's version and `re._compile`'s bytecode are the ones recorded; a key already in
    the cache is left alone and the cache is never filled past `re._MAXCACHE`. Called by
    `gmodsctl.cli` before it imports click; returns how many patterns were put in."""
    seeds = shipped_seeds()
    if seeds is None or _CODE is None:
        return 0
    R: Any = re
    cache = R._cache
    room = getattr(R, "_MAXCACHE", 0) - len(cache)
    done = 0
    engine = _CODE[0]
    for (pattern, flags), (final_flags, program, groups, groupindex, indexgroup) in \
            seeds.items():
        key = (type(pattern), pattern, flags)
        if done >= room:
            break
        if key not in cache:
            cache[key] = engine.compile(pattern, final_flags, list(program), groups,
                                        dict(groupindex), indexgroup)
            done += 1
    return done


def shipped_seeds() -> dict[tuple[Any, int], tuple[Any, ...]] | None:
    """The shipped seeds, or None where they do not apply: another engine or Python
    version, a `re` whose `_compile` is not the recorded one (how it keys its cache), or
    GMODSCTL_REGEX_COMPILE=1."""
    if _CODE is None:
        return None
    try:
        from gmodsctl import _regex_seeds
    except ImportError:
        return None
    R: Any = re
    compile_fn = getattr(getattr(R, "_compile", None), "__code__", None)
    if _regex_seeds.ENGINE != (getattr(_CODE[0], "MAGIC", None), tuple(sys.version_info[:2])) \
            or type(getattr(R, "_cache", None)) is not dict or compile_fn is None \
            or compile_fn.co_code != _regex_seeds.RE_COMPILE:
        return None
    return cast("dict[tuple[Any, int], tuple[Any, ...]]", _regex_seeds.SEEDS)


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
