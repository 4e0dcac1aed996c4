"""Hostile inputs of issue 28, each with the guarantees of tests/cli/test_hostile.py: a
located error or a usage error, no traceback, no internal error, bounded time, and every
file left as it was."""

from __future__ import annotations

from pathlib import Path

from tests.cli.test_hostile import invoke


def test_the_size_limit_holds_for_files_found_in_a_folder(tmp_path: Path) -> None:
    big = tmp_path / "big"
    big.mkdir()
    (big / "huge.gmods").write_bytes(b"model m\ngoal A\n" + b"//\n" * (23 * 2 ** 20))
    for target in (big, big / "huge.gmods"):
        code, out = invoke("check", str(target))
        assert code == 2 and "64 MiB" in out, out


def test_a_lone_surrogate_escape_is_a_located_error(tmp_path: Path) -> None:
    m = tmp_path / "s.gmods"
    m.write_text('model m\ngoal A(k)\ntitle "a\\ud800b"\n')
    for command in ("check", "show", "verify"):
        code, out = invoke(command, str(m))
        assert code == 1 and f"{m}:3:7" in out and "surrogate" in out, (command, out)
    code, out = invoke("export", str(m), "-o", str(tmp_path / "out"))
    assert code != 0 and "surrogate" in out and not (tmp_path / "out").exists()
    (tmp_path / "ok.gmods").write_text("model m\ngoal A(k)\n")
    t = tmp_path / "s.trace"
    t.write_text('model "ok.gmods"\nstart k="\\ud800"\n')
    code, out = invoke("run", str(t))
    assert code != 0 and ":2:" in out and "surrogate" in out, out
    # a whole pair is a character
    (tmp_path / "pair.gmods").write_text('model m\ngoal A\ntitle "\\ud83d\\ude00"\n')
    assert invoke("check", str(tmp_path / "pair.gmods"))[0] == 0
