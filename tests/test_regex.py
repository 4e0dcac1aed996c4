"""The regular expressions compiled ahead (gmodsctl/_regex.py) are `re.compile`'s.

A pattern object's `==` compares its flags, its text and its matching program, so each
shipped pattern must equal the one `re.compile` makes; the shipped module must be what
the generator writes now, and a wrong program must be caught.
"""

from __future__ import annotations

import re
import subprocess
import sys
from typing import Any

import pytest

from gmodsctl import _regex
from tests.conftest import ROOT

SHIPPED = _regex._CODE is not None
needs_shipped = pytest.mark.skipif(not SHIPPED, reason="generated for CPython 3.11's engine")


def _entries() -> list[tuple[Any, int]]:
    return sorted(_regex._CODE[1], key=repr) if _regex._CODE is not None else []


@needs_shipped
def test_every_shipped_pattern_is_re_compiles(monkeypatch: pytest.MonkeyPatch) -> None:
    expected = {key: re.compile(*key) for key in _entries()}
    assert len(expected) > 25

    def no_fallback(*_: object) -> None:
        raise AssertionError("compiled again instead of from the shipped program")

    monkeypatch.setattr(re, "compile", no_fallback)
    for (pattern, flags), want in expected.items():
        got = _regex.compile(pattern, flags)
        assert got == want, pattern
        assert (got.groups, got.groupindex, got.flags) == \
            (want.groups, want.groupindex, want.flags)


@needs_shipped
def test_the_package_patterns_come_from_the_shipped_module() -> None:
    from gmodsctl.parse import fast

    key = (fast._TRIGGER_LINE.pattern, 0)
    assert key in dict.fromkeys(_entries())
    assert fast._TRIGGER_LINE == re.compile(fast._TRIGGER_LINE.pattern)
    m = fast._TRIGGER_LINE.fullmatch("trigger go(spot) : Lead0 -> Task0_1")
    assert m is not None and m.group(2) == "go"


@needs_shipped
def test_shipped_module_is_what_the_generator_writes() -> None:
    done = subprocess.run([sys.executable, "scripts/gen_regex_code.py", "--check"],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@needs_shipped
def test_a_wrong_program_is_caught() -> None:
    """Seeded: one pattern's program handed to the engine for another's text."""
    assert _regex._CODE is not None
    engine, code = _regex._CODE
    (a, fa), (b, fb) = _entries()[:2]
    flags, program, groups, groupindex, indexgroup = code[(b, fb)]
    wrong = engine.compile(a, flags, list(program), groups, dict(groupindex), indexgroup)
    assert wrong != re.compile(a, fa)
    assert _regex.program(a, fa) == code[(a, fa)]       # the generator's own reading


def test_a_pattern_not_shipped_is_compiled() -> None:
    p = _regex.compile(r"zeta-(\d+)-nobody-uses-this", re.I)
    assert p == re.compile(r"zeta-(\d+)-nobody-uses-this", re.I)
    assert p.fullmatch("ZETA-12-nobody-uses-this") is not None


def test_another_engine_turns_the_shortcut_off(monkeypatch: pytest.MonkeyPatch) -> None:
    from gmodsctl import _regex_code

    monkeypatch.setattr(_regex_code, "ENGINE", (0, (3, 11)))
    assert _regex._code() is None
    monkeypatch.undo()
    monkeypatch.setenv("GMODSCTL_REGEX_COMPILE", "1")
    assert _regex._code() is None


# the patterns a start compiles outside the package, put in re's cache (_regex.seed)

def _seeds() -> dict[tuple[Any, int], tuple[Any, ...]]:
    return dict(_regex.shipped_seeds() or {})


needs_seeds = pytest.mark.skipif(_regex.shipped_seeds() is None,
                                 reason="recorded against CPython 3.11's re (re._compile)")


@needs_seeds
def test_every_seed_is_re_compiles(monkeypatch: pytest.MonkeyPatch) -> None:
    seeds = _seeds()
    assert len(seeds) > 15
    monkeypatch.setattr(re, "_cache", {})
    assert _regex.seed() == len(seeds)
    cache = re._cache  # type: ignore[attr-defined]
    for pattern, flags in seeds:
        got = cache[type(pattern), pattern, flags]
        want = re._compiler.compile(pattern, flags)  # type: ignore[attr-defined]
        assert got == want, pattern
        assert (got.groups, got.groupindex, got.flags) == \
            (want.groups, want.groupindex, want.flags)
        assert re.compile(pattern, flags) is got      # what re.compile now returns


@needs_seeds
def test_seeding_keeps_what_is_cached_and_the_cache_bound(
        monkeypatch: pytest.MonkeyPatch) -> None:
    (pattern, flags), *_ = _seeds()
    mine = re._compiler.compile(pattern, flags)  # type: ignore[attr-defined]
    monkeypatch.setattr(re, "_cache", {(type(pattern), pattern, flags): mine})
    monkeypatch.setattr(re, "_MAXCACHE", 5)
    assert _regex.seed() == 4                    # room for 4 more, the cached one kept
    assert re._cache[type(pattern), pattern, flags] is mine  # type: ignore[attr-defined]
    assert len(re._cache) == 5  # type: ignore[attr-defined]


@needs_seeds
def test_another_re_turns_seeding_off(monkeypatch: pytest.MonkeyPatch) -> None:
    from gmodsctl import _regex_seeds

    monkeypatch.setattr(re, "_cache", {})
    monkeypatch.setattr(_regex_seeds, "RE_COMPILE", b"\x00")    # re._compile changed
    assert _regex.seed() == 0
    monkeypatch.undo()
    monkeypatch.setattr(re, "_cache", {})
    monkeypatch.setattr(_regex_seeds, "ENGINE", (0, (3, 11)))
    assert _regex.seed() == 0 and re._cache == {}  # type: ignore[attr-defined]


_START = r"""
import os, re, sys
from re import _compiler
seen = []
original = _compiler.compile
def record(pattern, flags=0):
    seen.append((pattern, flags))
    return original(pattern, flags)
_compiler.compile = record
import gmodsctl.cli as cli
try:
    cli.cli.main(args=["run", sys.argv[1]], prog_name="gmodsctl")
except SystemExit:
    pass
from gmodsctl import _regex_seeds
print(len(seen), len([k for k in seen if k in _regex_seeds.SEEDS]), file=sys.stderr)
"""


@needs_seeds
def test_a_start_compiles_no_seeded_pattern(tmp_path: Any) -> None:
    """A start-only `run` in a fresh interpreter: with the seeds, none of the seeded
    patterns is compiled; without them (GMODSCTL_REGEX_COMPILE=1), many are."""
    import os

    trace = tmp_path / "start.trace"
    trace.write_text(f'model "{ROOT / "specs" / "ied.gmods"}"\nstart\n')
    counts = []
    for extra in ({}, {"GMODSCTL_REGEX_COMPILE": "1"}):
        done = subprocess.run([sys.executable, "-c", _START, str(trace)], cwd=tmp_path,
                              capture_output=True, text=True,
                              env={**os.environ, "PYTHONPATH": str(ROOT), **extra})
        assert "1 steps: 1 passed" in done.stdout, done.stderr
        counts.append(tuple(int(x) for x in done.stderr.split()[-2:]))
    (_, seeded_compiled), (_, seeded_without) = counts
    assert seeded_compiled == 0
    assert seeded_without > 15
