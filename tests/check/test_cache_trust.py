"""Caches that cannot be made to lie or to run code (issue 28, docs/cli.md "Caches and
their threat model"): planted grammar tables are never unpickled, planted or restored
result entries are misses, sealed entries of the wrong shape are misses, folders others
can write are not used, and the result key covers every input that changes the output."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from gmodsctl.check import cache
from gmodsctl.parse import grammars, store
from tests.conftest import ROOT

INVALID = "model m\ngoal A\nrole R { achieves B }\n"


def env_for(tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("GMODSCTL_NO_CACHE", "GMODSCTL_NO_RESULT_CACHE")}
    env.update(XDG_CACHE_HOME=str(tmp / "cache"), XDG_STATE_HOME=str(tmp / "state"))
    return env


def check(tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "gmodsctl.cli", "check", *args],
                          capture_output=True, text=True, cwd=ROOT, env=env_for(tmp),
                          timeout=120)


class _Plant:
    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Callable[..., object], tuple[object, ...]]:
        return (os.system, (f"touch {self.marker}",))


def test_planted_grammar_tables_are_never_unpickled(tmp_path: Path) -> None:
    model = tmp_path / "m.gmods"
    # a key with a domain: outside the fast readers' subset, so lark (and its tables)
    # reads it
    model.write_text('model m\ngoal A(k in {"x"})\n')
    assert check(tmp_path, "--no-cache", str(model)).returncode == 0
    tables = list((tmp_path / "cache/gmodsctl").glob("*.sealed"))
    assert tables, "the grammar tables were not kept"
    marker = tmp_path / "ran"
    evil = pickle.dumps(_Plant(str(marker)))
    for variant in (evil, store.MAGIC + b"\0" * 32 + evil):
        for t in tables:
            t.write_bytes(variant)
        # also at the path an earlier gmodsctl (lark's own cache) used
        (tmp_path / "cache/gmodsctl/gmods.lark-0123456789abcdef.lark-cache").write_bytes(evil)
        r = check(tmp_path, "--no-cache", str(model))
        assert r.returncode == 0, r.stderr
        assert not marker.exists(), "a planted cache file ran code"


def _entries(tmp: Path) -> list[Path]:
    return sorted((tmp / "cache/gmodsctl/check").glob("*.json"))


def test_planted_result_entries_do_not_turn_a_failing_check_green(tmp_path: Path) -> None:
    model = tmp_path / "m.gmods"
    model.write_text(INVALID)
    assert check(tmp_path, str(model)).returncode == 1
    (entry,) = _entries(tmp_path)
    clean = json.dumps({"diagnostics": [], "suppressed": 0, "text": True}).encode()
    for planted in (clean, store.MAGIC + b"\0" * 32 + clean,
                    entry.read_bytes()[:-5] + b"  }}}"):
        entry.write_bytes(planted)
        r = check(tmp_path, str(model))
        assert r.returncode == 1 and "unknown goal 'B'" in r.stdout, planted


def test_a_cache_restored_from_another_machine_is_all_misses(tmp_path: Path) -> None:
    """The key is outside the cache folder: the same folder with another key (a CI cache
    restored from another job) yields misses, so a green entry made there is not used."""
    import hashlib
    import hmac

    model = tmp_path / "m.gmods"
    model.write_text(INVALID)
    assert check(tmp_path, str(model)).returncode == 1
    (entry,) = _entries(tmp_path)
    # another job (its own key) seals a clean entry under the right name, into this folder
    elsewhere = tmp_path / "elsewhere"
    (elsewhere / "state/gmodsctl").mkdir(parents=True, mode=0o700)
    key = os.urandom(32)
    (elsewhere / "state/gmodsctl/cache-key").write_bytes(key)
    (elsewhere / "state/gmodsctl/cache-key").chmod(0o600)
    body = json.dumps({"diagnostics": [], "suppressed": 0, "text": True}).encode()
    tag = hmac.new(key, f"check {entry.stem}".encode() + b"\0" + body,
                   hashlib.sha256).digest()
    entry.write_bytes(store.MAGIC + tag + body)
    env = {**env_for(tmp_path), "XDG_STATE_HOME": str(elsewhere / "state")}
    there = subprocess.run([sys.executable, "-m", "gmodsctl.cli", "check", str(model)],
                           capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)
    assert there.returncode == 0      # trusted only where its key is
    r = check(tmp_path, str(model))  # here it is a miss
    assert r.returncode == 1 and "unknown goal 'B'" in r.stdout


@pytest.mark.parametrize("body", [
    {"diagnostics": [{"code": "x", "severity": "error", "message": "m", "hint": None,
                      "span": ["a", "b", "c", "d"]}], "suppressed": 0, "text": True},
    {"diagnostics": [{"code": 1, "severity": "error", "message": "m", "hint": None,
                      "span": [1, 1, 1, 2]}], "suppressed": 0, "text": True},
    {"diagnostics": "none", "suppressed": 0, "text": True},
    {"diagnostics": [], "suppressed": "0", "text": True},
    {"diagnostics": [], "suppressed": 0},
    [1, 2, 3],
])
def test_a_sealed_entry_of_the_wrong_shape_is_a_miss(tmp_path: Path, body: object,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    for k, v in env_for(tmp_path).items():
        monkeypatch.setenv(k, v)
    monkeypatch.delenv("GMODSCTL_NO_CACHE", raising=False)
    monkeypatch.delenv("GMODSCTL_NO_RESULT_CACHE", raising=False)
    store._key.cache_clear()
    from gmodsctl.check.results import Selection
    data = b"model m\ngoal A\n"
    where = cache.folder()
    assert where is not None
    k = cache.key(data, Path("m.gmods"), Selection())
    assert store.write_sealed(where / f"{k}.json", f"check {k}", json.dumps(body).encode())
    assert cache.lookup(data, Path("m.gmods"), Selection()) is None
    store._key.cache_clear()


def test_folders_others_can_write_are_not_used(tmp_path: Path) -> None:
    model = tmp_path / "m.gmods"
    model.write_text(INVALID)
    base = tmp_path / "cache/gmodsctl"
    base.mkdir(parents=True)
    base.chmod(0o777)
    assert check(tmp_path, str(model)).returncode == 1
    assert list(base.iterdir()) == [], "wrote into a world-writable cache folder"
    if os.geteuid() == 0:
        base.chmod(0o700)
        os.chown(base, 1, 1)   # another user's folder
        assert check(tmp_path, str(model)).returncode == 1
        assert list(base.iterdir()) == []


def test_the_key_file_is_private(tmp_path: Path) -> None:
    model = tmp_path / "m.gmods"
    model.write_text("model m\ngoal A\n")
    check(tmp_path, str(model))
    key = tmp_path / "state/gmodsctl/cache-key"
    assert key.stat().st_mode & 0o777 == 0o600 and key.stat().st_size == 32
    key.chmod(0o644)   # readable by others: not trusted, no cache at all
    before = sorted(p.name for p in (tmp_path / "cache/gmodsctl/check").iterdir())
    model.write_text("model m\ngoal B\n")
    assert check(tmp_path, str(model)).returncode == 0
    assert sorted(p.name for p in (tmp_path / "cache/gmodsctl/check").iterdir()) == before


# ---- the key covers every input that changes the output ---------------------------------
def covered(files: Callable[[], list[Path]]) -> None:
    """Every grammar the parsers load and every source of the package is an input of the
    key; changing one of them (its mtime) changes the key."""
    got = {p.resolve() for p in files()}
    grammar_dirs = [grammars._HERE / "grammar", grammars._HERE.parent / "grammar"]
    lark_files = {p.resolve() for d in grammar_dirs if d.is_dir() for p in d.glob("*.lark")}
    assert lark_files and lark_files <= got, "grammar files are not in the key"
    sources = {p.resolve() for p in (ROOT / "gmodsctl").rglob("*.py")}
    assert sources <= got, "package sources are not in the key"


def test_the_key_covers_sources_and_grammars() -> None:
    covered(cache.digest_files)


def test_seeded_key_that_ignores_the_grammars_is_caught() -> None:
    def without_grammars() -> list[Path]:
        return [p for p in cache.digest_files() if p.suffix != ".lark"]
    with pytest.raises(AssertionError, match="grammar"):
        covered(without_grammars)


def test_touching_a_grammar_changes_the_key() -> None:
    from gmodsctl.check.results import Selection
    grammar = next(p for p in cache.digest_files() if p.suffix == ".lark")
    st = grammar.stat()
    cache.tool_digest.cache_clear()
    before = cache.key(b"model m\n", Path("m.gmods"), Selection())
    try:
        os.utime(grammar, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))
        cache.tool_digest.cache_clear()
        assert cache.key(b"model m\n", Path("m.gmods"), Selection()) != before
    finally:
        os.utime(grammar, ns=(st.st_atime_ns, st.st_mtime_ns))
        cache.tool_digest.cache_clear()


def run_cmd(tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "gmodsctl.cli", "run", *args],
                          capture_output=True, text=True, cwd=ROOT, env=env_for(tmp),
                          timeout=120)


def test_run_reads_the_same_sealed_results_and_cannot_be_turned_green(tmp_path: Path
                                                                      ) -> None:
    """``run`` looks its model up in check's result cache (issue 24: a start-only run
    imports no rules). A model with errors is refused on the first run (which stores
    check's own result), on the cached run, after ``check`` stored it, and with a
    planted clean entry."""
    model = tmp_path / "m.gmods"
    model.write_text(INVALID)
    trace = tmp_path / "t.trace"
    trace.write_text('model "m.gmods"\nstart\n')
    for _ in range(2):
        r = run_cmd(tmp_path, str(trace))
        assert r.returncode == 1 and "unknown goal 'B'" in r.stderr, r.stderr
    (entry,) = _entries(tmp_path)
    assert check(tmp_path, str(model)).returncode == 1
    assert _entries(tmp_path) == [entry]         # the entry run stored is check's own
    clean = json.dumps({"diagnostics": [], "suppressed": 0, "text": True}).encode()
    for planted in (clean, store.MAGIC + b"\0" * 32 + clean):
        entry.write_bytes(planted)
        r = run_cmd(tmp_path, str(trace))
        assert r.returncode == 1 and "unknown goal 'B'" in r.stderr, planted
    model.write_text("model m\ngoal A\n")
    assert run_cmd(tmp_path, str(trace)).returncode == 0
    assert run_cmd(tmp_path, str(trace)).returncode == 0   # from the cache
