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
