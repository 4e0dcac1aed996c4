"""`check` and `run` end their process with os._exit once their output is flushed
(gmodsctl/cli/__init__.py, `main`): what the process writes and its exit status must be
exactly what the command gives in-process, large outputs and closed pipes included."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from gmodsctl.cli import cli
from tests.conftest import ROOT

EXE = str(Path(sys.executable).with_name("gmodsctl"))
BUFFERED = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
"""As a user's shell has it: stdout into a pipe is block-buffered, so output not flushed
before os._exit would be lost (this machine sets PYTHONUNBUFFERED)."""


@pytest.mark.parametrize("argv", [
    ["check", "--no-cache", "tests/models/invalid"],              # many diagnostics, exit 1
    ["check", "--no-cache", "--format", "json", "tests/models/invalid"],
    ["check", "--no-cache", "specs/ied.gmods"],                    # clean, exit 0
    ["check", "--disable", "NO-SUCH-CODE", "specs/ied.gmods"],     # usage error, exit 2
    ["run", "--state", "examples/ied/patrol-and-reassign.trace"],
])
def test_the_process_writes_and_exits_as_the_command_does(argv: list[str]) -> None:
    inproc = CliRunner().invoke(cli, argv)
    done = subprocess.run([EXE, *argv], cwd=ROOT, capture_output=True, text=True,
                          env=BUFFERED)
    assert done.returncode == inproc.exit_code
    assert done.stdout == inproc.stdout
    assert len(done.stdout) > 0 or done.returncode == 2


def test_a_message_exit_prints_it_and_exits_1() -> None:
    code = ("import sys; from gmodsctl.cli import _hard_exit; sys.stdout.write('kept'); "
            "_hard_exit('why it stopped')")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=BUFFERED)
    assert (done.returncode, done.stdout, done.stderr) == (1, "kept", "why it stopped\n")


def test_output_into_a_closed_pipe_exits_141_without_a_traceback(tmp_path: Path) -> None:
    big = tmp_path / "many.gmods"
    body = "".join(f"goal G{i}(a) and {{\n    goal L{i}(a)\n}}\n" for i in range(3000))
    big.write_text("model many\n" + body)       # 3,000 roots: 0.9 MB of JSON diagnostics
    p = subprocess.Popen([EXE, "check", "--no-cache", "--format", "json", str(big)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=BUFFERED)
    assert p.stdout is not None and p.stderr is not None
    p.stdout.read(10)
    p.stdout.close()
    err = p.stderr.read().decode()
    p.wait(timeout=60)
    assert p.returncode in (1, 141) and "Traceback" not in err, err


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
@pytest.mark.parametrize("argv", [["check", "specs/ied.gmods"], ["show", "specs/ied.gmods"],
                                  ["check", "--format", "json", "specs"]])
def test_output_that_cannot_be_written_is_a_one_line_error(argv: list[str]) -> None:
    """A full disk (/dev/full) is the environment's failure: one line naming it, exit 2,
    no traceback and no "this is a bug"."""
    with open("/dev/full", "w") as full:
        done = subprocess.run([EXE, *argv], cwd=ROOT, stdout=full, stderr=subprocess.PIPE,
                              text=True, env=BUFFERED)
    assert done.returncode == 2
    assert done.stderr == "gmodsctl: cannot write the output: No space left on device\n"


@pytest.mark.parametrize("argv", [["check", "specs/ied.gmods"], ["check", "tests/models/invalid"],
                                  ["run", "examples/ied/patrol-and-reassign.trace"],
                                  ["show", "specs/ied.gmods"]])
def test_a_closed_stdout_is_no_traceback(argv: list[str]) -> None:
    """`gmodsctl check >&-`: Python starts with sys.stdout None; the command still exits
    with its status, quietly."""
    inproc = CliRunner().invoke(cli, argv)
    done = subprocess.run([EXE, *argv], cwd=ROOT, stderr=subprocess.PIPE, text=True,
                          env=BUFFERED, preexec_fn=lambda: os.close(1))   # fd 1 closed
    assert "Traceback" not in done.stderr and "internal error" not in done.stderr, done.stderr
    assert done.returncode == inproc.exit_code
