"""Hostile inputs of issue 28, each with the guarantees of tests/cli/test_hostile.py: a
located error or a usage error, no traceback, no internal error, bounded time, and every
file left as it was."""

from __future__ import annotations

from pathlib import Path

import pytest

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


@pytest.mark.parametrize("table,expect", [
    ('[tool.gmodsctl]\ndisable = "no-role"\n', "must be a list"),
    ('[tool.gmodsctl]\ndisable = ["no-rule-like-this"]\n', "unknown rule code"),
    ('[tool.gmodsctl]\nenable = [1, 2]\n', "must be a list"),
    ('[tool.gmodsctl]\ndisabled = ["no-role"]\n', "unknown setting 'disabled'"),
    ("[tool]\ngmodsctl = 3\n", "must be a table"),
    ('[tool.gmodsctl\ndisable = ["no-role"]\n', "not valid TOML"),
])
def test_silent_configuration_is_an_error(tmp_path: Path, table: str, expect: str) -> None:
    from gmodsctl.check.results import selection_for
    selection_for.cache_clear()
    (tmp_path / "pyproject.toml").write_text(table)
    m = tmp_path / "m.gmods"
    m.write_text("model m\ngoal A\n")
    for command in ("check", "run"):
        target = m
        if command == "run":
            target = tmp_path / "t.trace"
            target.write_text('model "m.gmods"\nstart\n')
        code, out = invoke(command, str(target))
        assert code == 2 and expect in out and "pyproject.toml" in out, (command, out)
    selection_for.cache_clear()


def test_run_until_must_be_positive() -> None:
    from tests.conftest import ROOT
    code, out = invoke("run", "--until", "-1", str(ROOT / "examples/recon/appendix-e.trace"))
    assert code == 2 and "--until" in out


def test_an_import_cannot_inject_text(tmp_path: Path) -> None:
    """An aT3 name with line breaks stays inside its comment and string: the imported
    model has no property, and import checks that its output reads back."""
    goal = tmp_path / "M.goal"
    goal.write_text('<GoalDiagram>\n<Goal id="1" name="Root&#10;property Injected : never '
                    'A is active&#10;//&#13;goal Sneak&#8232;x">'
                    '<parameter name="k&#13;x"/></Goal>\n</GoalDiagram>\n')
    out = tmp_path / "out.gmods"
    code, text = invoke("import", str(goal), "-o", str(out))
    assert code == 0, text
    from gmodsctl.parse import parse_model_file
    m = parse_model_file(out)
    assert not m.properties and [g.name for g in m.goals] == [m.goals[0].name]
    assert all(line.startswith(("//", "model", "@", "goal")) or not line.strip()
               for line in out.read_text().splitlines())


def test_export_says_what_it_removed(tmp_path: Path) -> None:
    m = tmp_path / "m.gmods"
    m.write_text('model m\ntitle "bell\\u0007here"\n@label("tab\\u0001x") goal A\n')
    code, out = invoke("export", str(m), "-o", str(tmp_path / "x"))
    assert code == 0 and "control characters" in out, out


def test_a_role_file_diagnostic_shows_the_role_file_line(tmp_path: Path) -> None:
    import shutil

    from tests.conftest import ROOT
    src = ROOT / "tests/at3/files"
    shutil.copy(src / "WarehouseGoalModel.goal", tmp_path)
    role = (src / "WarehouseRoleModel.role").read_text()
    (tmp_path / "WarehouseRoleModel.role").write_text(
        role.replace('name="Ship Order"', 'name="Ship Orders"'))
    code, out = invoke("check", str(tmp_path / "WarehouseGoalModel.goal"))
    assert code == 1 and "WarehouseRoleModel.role:" in out, out
    excerpt = [x for x in out.splitlines() if " | " in x and x.strip()[0].isdigit()]
    assert excerpt and "Ship Orders" in excerpt[0], out


def test_fifos_and_devices_are_never_read(tmp_path: Path) -> None:
    """A FIFO (which would block) or a device (which would never end) given as a trace,
    an aT3 file, or found by fmt in a folder: a usage error or skipped, at once."""
    import os
    fifo = tmp_path / "x.trace"
    os.mkfifo(fifo)
    gfifo = tmp_path / "x.goal"
    os.mkfifo(gfifo)
    os.mkfifo(tmp_path / "y.gmods")
    for args in (("run", str(fifo)), ("run", "/dev/zero"), ("import", str(gfifo)),
                 ("import", "/dev/zero")):
        code, out = invoke(*args)
        assert code == 2 and "not a regular file" in out, (args, out)
    code, out = invoke("fmt", str(tmp_path))
    assert code in (0, 2), out
