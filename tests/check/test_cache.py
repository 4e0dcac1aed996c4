"""The result cache of `check`: a hit prints exactly what a fresh check prints, and any
change to the file, the rule selection or the cache entry itself is a miss."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from gmodsctl.check import cache
from gmodsctl.check.results import Selection
from gmodsctl.cli import cli

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted([*ROOT.glob("specs/*.gmods"), *ROOT.glob("tests/models/invalid/*.gmods")])


def _check(tmp: Path, *args: str) -> tuple[int, str]:
    env = {"XDG_CACHE_HOME": str(tmp / "cache"), "GMODSCTL_NO_RESULT_CACHE": ""}
    r = CliRunner().invoke(cli, ["check", *args], env=env)
    return r.exit_code, r.output


@pytest.fixture(autouse=True)
def _cache_on(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("GMODSCTL_NO_CACHE", raising=False)
    monkeypatch.delenv("GMODSCTL_NO_RESULT_CACHE", raising=False)


@pytest.mark.parametrize("fmt", ["text", "json", "sarif", "github"])
def test_a_hit_prints_what_a_fresh_check_prints(tmp_path: Path, fmt: str) -> None:
    args = ["--format", fmt, *map(str, FILES)]
    fresh = _check(tmp_path, "--no-cache", *args)
    assert not (tmp_path / "cache/gmodsctl/check").exists()  # --no-cache writes nothing
    first = _check(tmp_path, *args)
    entries = list((tmp_path / "cache/gmodsctl/check").glob("*.json"))
    assert len(entries) == len(FILES)
    second = _check(tmp_path, *args)
    assert fresh == first == second
    assert fresh[0] == 1  # the invalid models do fail


def test_changes_are_misses(tmp_path: Path) -> None:
    model = tmp_path / "m.gmods"
    shutil.copy(ROOT / "specs/ied.gmods", model)
    assert _check(tmp_path, str(model))[0] == 0
    model.write_text(model.read_text().replace("achieves PatrolArea", "achieves PatrolAera", 1))
    code, out = _check(tmp_path, str(model))
    assert code == 1 and "unknown-name" in out
    code, out = _check(tmp_path, "--disable", "unknown-name", "--disable", "no-role",
                       str(model))
    assert code == 0 and "unknown-name" not in out
    # a corrupt entry is ignored, not believed
    for entry in (tmp_path / "cache/gmodsctl/check").glob("*.json"):
        entry.write_text('{"diagnostics": [{"code": 1}]')
    code, out = _check(tmp_path, str(model))
    assert code == 1 and "unknown-name" in out


def test_an_unwritable_cache_still_checks(tmp_path: Path) -> None:
    (tmp_path / "cache").write_text("a file where the cache folder would be")
    model = tmp_path / "m.gmods"
    model.write_text("model m\ngoal A\nrole R { achieves B }\n")
    for _ in range(2):
        code, out = _check(tmp_path, str(model))
        assert code == 1 and "unknown goal 'B'" in out


def test_the_key_covers_bytes_selection_and_kind() -> None:
    p = Path("a.gmods")
    k = cache.key(b"model m\n", p, Selection())
    assert k != cache.key(b"model n\n", p, Selection())
    assert k != cache.key(b"model m\n", p, Selection(disable=frozenset({"no-role"})))
    assert k != cache.key(b"model m\n", p, Selection(enable=frozenset({"C5.1-literal"})))
    assert k == cache.key(b"model m\n", Path("elsewhere/b.gmods"), Selection())
    assert cache.lookup(b"model m\n", Path("m.goal"), Selection()) is None  # never cached


def test_the_key_covers_the_pyproject_bytes() -> None:
    p = Path("a.gmods")
    base = Selection(Path("x/pyproject.toml"), b"[tool.gmodsctl]\ndisable = []\n")
    k = cache.key(b"model m\n", p, base)
    assert k != cache.key(b"model m\n", p, Selection())
    assert k != cache.key(b"model m\n", p, Selection(base.source, base.data + b"\n"))
    assert k != cache.key(b"model m\n", p, Selection(Path("y/pyproject.toml"), base.data))
    assert k == cache.key(b"model m\n", p, Selection(base.source, base.data))


def test_a_hit_reads_no_toml_and_a_changed_pyproject_is_read(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The cache keys on the pyproject.toml's bytes: a hit parses no TOML (start-up), and
    a pyproject.toml edited since (made invalid, or selecting otherwise) is never a hit."""
    from gmodsctl.check import results

    results.selection_for.cache_clear()
    results._parsed.cache_clear()
    project = tmp_path / "project"
    project.mkdir()
    py = project / "pyproject.toml"
    py.write_text('[tool.gmodsctl]\ndisable = ["no-role"]\n')
    model = project / "m.gmods"
    model.write_text("model m\ngoal A\nrole R { achieves B }\n")
    code, out = _check(tmp_path, str(model))
    assert code == 1 and "unknown goal 'B'" in out
    results.selection_for.cache_clear()
    results._parsed.cache_clear()
    parsed: list[Path | None] = []
    real = results._parsed

    def counting(source: Path | None, data: bytes) -> results.Config:
        parsed.append(source)
        return real(source, data)

    monkeypatch.setattr(results, "_parsed", counting)
    assert _check(tmp_path, str(model)) == (code, out)
    assert parsed == []                       # the hit read no TOML
    py.write_text('[tool.gmodsctl]\ndisable = ["unknown-name", "no-role"]\n')
    results.selection_for.cache_clear()
    assert _check(tmp_path, str(model))[0] == 0
    assert parsed == [py]
    py.write_text("[tool.gmodsctl\n")        # invalid TOML: an error, not an old entry
    results.selection_for.cache_clear()
    code, out = _check(tmp_path, str(model))
    assert code == 2 and "not valid TOML" in out
    results.selection_for.cache_clear()


def test_the_installation_walk_is_os_walks(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                           ) -> None:
    """The digest's file list is os.walk's (sorted, top-down, links to folders listed but
    not entered: a link to a parent must not loop), over a planted tree."""
    import os

    pkg = tmp_path / "gmodsctl"
    (pkg / "check").mkdir(parents=True)
    (pkg / "sub" / "__pycache__").mkdir(parents=True)
    for rel in ("a.py", "b.txt", "check/cache.py", "sub/z.py", "sub/__pycache__/z.py",
                "sub/y.lark"):
        (pkg / rel).write_text("x")
    (pkg / "sub" / "loop").symlink_to(pkg, target_is_directory=True)
    (tmp_path / "grammar").mkdir()
    (tmp_path / "grammar" / "g.lark").write_text("x")
    monkeypatch.setattr(cache, "__file__", str(pkg / "check" / "cache.py"))
    expected: list[Path] = []
    for root in (pkg, tmp_path / "grammar"):
        for dirpath, dirnames, files in os.walk(root):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            expected.extend(Path(dirpath, n) for n in sorted(files)
                            if n.endswith((".py", ".lark")))
    assert cache.digest_files() == expected
    assert [p.name for p in expected] == ["a.py", "cache.py", "y.lark", "z.py", "g.lark"]
