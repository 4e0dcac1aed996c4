"""Instant startup (issue 15): commands import only what they use, the help lines are the
commands' own, and the grammar cache never needs a writable home."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from gmodsctl.cli import COMMANDS, cli
from tests.conftest import ROOT

HEAVY = ("z3", "numpy", "matplotlib", "networkx", "dask", "prompt_toolkit")


def test_version_and_check_import_nothing_heavy() -> None:
    for args in (["--version"], ["check", "specs/ied.gmods"], ["--help"]):
        code = (f"import sys\nfrom gmodsctl.cli import main\ntry:\n    main({args!r})\n"
                "except SystemExit:\n    pass\nprint('MODULES', *sorted(sys.modules))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True, cwd=ROOT).stdout
        mods = set(out.split("MODULES")[-1].split())
        loaded = {m.split(".")[0] for m in mods} & set(HEAVY)
        assert not loaded, (args, loaded)


def test_a_warm_start_loads_no_openssl_toml_or_allocation(tmp_path: Path) -> None:
    """Issue 24, target 2: `check` and a start-only `run` whose result is cached load
    neither OpenSSL (`_hashlib`: the digests are the built-in SHA-256), nor a TOML parser
    (the cache keys on pyproject.toml's bytes), nor numpy, networkx or allocation."""
    trace = tmp_path / "start.trace"
    trace.write_text(f'model "{ROOT / "specs/ied.gmods"}"\nstart\n')
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache"),
           "XDG_STATE_HOME": str(tmp_path / "state")}
    env.pop("GMODSCTL_NO_CACHE", None)
    env.pop("GMODSCTL_NO_RESULT_CACHE", None)
    # run shares check's entry (the same file, selection and installation)
    for n, args in enumerate((["check", "specs/ied.gmods"], ["check", "specs/ied.gmods"],
                              ["run", str(trace)], ["run", str(trace)])):
        code = (f"import sys\nfrom gmodsctl.cli import cli\ntry:\n    cli.main({args!r})\n"
                "except SystemExit:\n    pass\nprint('MODULES', *sorted(sys.modules))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True,
                             text=True, check=True, cwd=ROOT, env=env).stdout
        mods = set(out.split("MODULES")[-1].split())
        assert not {m.split(".")[0] for m in mods} & set(HEAVY), args
        assert "gmodsctl.allocation" not in mods and "_hashlib" not in mods, args
        # the first check parses the repository's pyproject.toml; then it is a hit
        assert ("tomllib" in mods) == (n == 0), (args, n)


def test_help_lines_are_the_commands_own() -> None:
    for name, (_, _, line) in COMMANDS.items():
        cmd = cli.get_command(None, name)  # type: ignore[arg-type]
        assert cmd is not None and cmd.name == name
        assert cmd.get_short_help_str(limit=500) == line, name


def test_read_only_home_still_works(tmp_path: Path) -> None:
    home = tmp_path / "home"
    home.mkdir()
    home.chmod(0o500)
    env = {k: v for k, v in os.environ.items() if k != "XDG_CACHE_HOME"}
    env["HOME"] = str(home)
    try:
        r = subprocess.run([sys.executable, "-m", "gmodsctl.cli", "check", "specs/ied.gmods"],
                           capture_output=True, text=True, cwd=ROOT, env=env)
        if os.geteuid() != 0:  # root can write anyway; the run must still succeed
            assert not (home / ".cache").exists()
        assert r.returncode == 0 and "0 errors" in r.stdout, r.stderr
    finally:
        home.chmod(0o700)


def test_shell_completion_scripts_and_answers() -> None:
    from click.testing import CliRunner

    for shell in ("bash", "zsh", "fish"):
        r = CliRunner().invoke(cli, ["completion", shell])
        assert r.exit_code == 0 and "_GMODSCTL_COMPLETE" in r.output
    env = {**os.environ, "_GMODSCTL_COMPLETE": "bash_complete", "COMP_WORDS": "gmodsctl ver",
           "COMP_CWORD": "1"}
    out = subprocess.run([str(Path(sys.executable).with_name("gmodsctl"))], env=env,
                         capture_output=True, text=True, cwd=ROOT).stdout
    assert "plain,verify" in out.splitlines()
    env["COMP_WORDS"], env["COMP_CWORD"] = "gmodsctl verify --prop", "2"
    out = subprocess.run([str(Path(sys.executable).with_name("gmodsctl"))], env=env,
                         capture_output=True, text=True, cwd=ROOT).stdout
    assert "plain,--property" in out.splitlines()


def test_every_command_and_option_says_what_it_does() -> None:
    import click

    missing = []

    def walk(cmd: click.Command, path: str) -> None:
        if not (cmd.help or "").strip():
            missing.append(path)
        if isinstance(cmd, click.Group):
            for n in cmd.list_commands(None):  # type: ignore[arg-type]
                sub = cmd.get_command(None, n)  # type: ignore[arg-type]
                assert sub is not None
                walk(sub, f"{path} {n}")
        for p in cmd.params:
            if isinstance(p, click.Option) and not p.help and "--help" not in p.opts:
                missing.append(f"{path} {p.opts[0]}")

    walk(cli, "gmodsctl")
    assert not missing, missing


def test_every_command_lists_its_exit_codes() -> None:
    for name in COMMANDS:
        cmd = cli.get_command(None, name)  # type: ignore[arg-type]
        assert cmd is not None and "Exit" in (cmd.help or ""), name


_PAUSED_START = r"""
import gc, sys
from gmodsctl import _start, cli
seen = []
original = cli._Group.get_command
def spy(self, ctx, name):
    seen.append(("importing", gc.isenabled()))
    out = original(self, ctx, name)
    seen.append(("imported", gc.isenabled(), gc.get_freeze_count() > 0))
    print(seen, file=sys.stderr, flush=True)
    return out
cli._Group.get_command = spy
sys.argv = ["gmodsctl", *sys.argv[1:]]
_start.main()
"""


def test_the_entry_point_starts_with_the_collector_off(tmp_path: Path) -> None:
    """Issue 24, target 2: the console entry point keeps the garbage collector off until
    the command is imported, then freezes what the start made and turns it on again for
    the command's work."""
    trace = tmp_path / "start.trace"
    trace.write_text(f'model "{ROOT / "specs/ied.gmods"}"\nstart\n')
    done = subprocess.run([sys.executable, "-c", _PAUSED_START, "run", str(trace)],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0 and "1 steps: 1 passed" in done.stdout, done.stderr
    assert "[('importing', False), ('imported', True, True)]" in done.stderr


def test_in_process_callers_keep_their_collector() -> None:
    import gc

    from gmodsctl.cli import main

    frozen = gc.get_freeze_count()
    assert gc.isenabled()
    try:
        main(["show", "--help"])
    except SystemExit:
        pass
    assert gc.isenabled() and gc.get_freeze_count() == frozen


def test_the_console_script_is_the_paused_entry_point() -> None:
    import tomllib

    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"gmodsctl": "gmodsctl._start:main"}
