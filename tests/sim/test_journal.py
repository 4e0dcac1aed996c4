"""The REPL never loses work (issue 14): an earlier journal is moved aside, never
truncated; a killed simulation resumes from its journal; quit asks like Ctrl-D; load
over unsaved work asks (REPL) or refuses without --discard (scripts)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from click.testing import CliRunner, Result
from prompt_toolkit.application import create_app_session
from prompt_toolkit.input import create_pipe_input
from prompt_toolkit.output import DummyOutput

from gmodsctl.cli import cli
from gmodsctl.sim.repl import run_repl
from tests.conftest import ROOT
from tests.sim.test_sim import START, session

MODEL = str(ROOT / "specs/recon.gmods")


def test_an_earlier_journal_is_moved_aside(tmp_path: Path) -> None:
    j = tmp_path / "recon.sim-journal"
    j.write_text(START + "\nevent formed by LeadForm[1]\n", encoding="utf-8")
    r = CliRunner().invoke(cli, ["sim", MODEL, "--journal", str(j)], input="history\n")
    assert r.exit_code == 0, r.output
    aside = tmp_path / "recon.sim-journal.1"
    assert aside.read_text(encoding="utf-8").count("\n") == 2
    assert "moved it to" in r.stderr and "--resume" in r.stderr
    r = CliRunner().invoke(cli, ["sim", MODEL, "--journal", str(aside), "--resume"],
                           input="history\n")
    assert "resumed 2 operations" in r.output


def test_a_killed_simulation_resumes(tmp_path: Path) -> None:
    j = tmp_path / "j.sim-journal"
    exe = Path(sys.executable).with_name("gmodsctl")
    p = subprocess.Popen([str(exe), "sim", MODEL, "--journal", str(j)], stdin=subprocess.PIPE,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, text=True)
    assert p.stdin is not None
    for line in (START, "event formed by LeadForm[1]", 'modify GoTo[1] level="LOW"'):
        p.stdin.write(line + "\n")
        p.stdin.flush()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if j.exists() and j.read_text(encoding="utf-8").count("\n") == 3:
            break
        time.sleep(0.05)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    assert j.read_text(encoding="utf-8").count("\n") == 3
    r = CliRunner().invoke(cli, ["sim", MODEL, "--journal", str(j), "--resume"],
                           input="show LeadMove[1]\n")
    assert "resumed 3 operations" in r.output and "level=*LOW" in r.output


def test_load_over_unsaved_work(tmp_path: Path) -> None:
    s = session(tmp_path)
    s.execute(START)
    other = tmp_path / "other.trace"
    other.write_text(f'model "{MODEL}"\n{START}\n', encoding="utf-8")
    reply = s.execute(f"load {other}")
    assert not reply.ok and "unsaved" in reply.text and len(s.ops) == 1
    assert s.execute(f"load {other} --discard").ok
    printed: list[str] = []
    s.execute("event formed by LeadForm[1]")
    with create_pipe_input() as inp, create_app_session(input=inp, output=DummyOutput()):
        inp.send_text(f"load {other}\r")
        inp.send_text("n\r")                    # no: keep the unsaved work
        inp.send_text("quit\r")                 # quit asks like Ctrl-D
        inp.send_text(str(tmp_path / "kept.trace") + "\r")
        assert run_repl(s, None, input=inp, output=DummyOutput(), echo=printed.append) == 0
    assert "not loaded" in "\n".join(printed)
    assert "event formed" in (tmp_path / "kept.trace").read_text(encoding="utf-8")


# ---- issue 28: a journal that does not replay cleanly is never rewritten ---------------
def _resume(j: Path, *extra: str) -> Result:
    return CliRunner().invoke(cli, ["sim", MODEL, "--journal", str(j), "--resume", *extra],
                              input="history\n")


GOOD = [START, "event formed by LeadForm[1]", 'modify GoTo[1] level="LOW"']


def test_a_bad_middle_line_stops_the_resume_and_changes_nothing(tmp_path: Path) -> None:
    j = tmp_path / "j.sim-journal"
    text = "\n".join([GOOD[0], "achieve Nothing[7]", *GOOD[1:]]) + "\n"
    j.write_text(text, encoding="utf-8")
    r = _resume(j)
    assert r.exit_code == 1, r.output
    err = r.stderr
    assert f"{j}:2:" in err and "Nothing[7]" in err and "--upto 1" in err
    assert "Traceback" not in err and "resumed" not in r.output
    assert j.read_text(encoding="utf-8") == text          # never rewritten
    r = _resume(j, "--upto", "1")                         # the user's choice
    assert r.exit_code == 0 and "resumed 1 operations" in r.output
    assert (tmp_path / "j.sim-journal.1").read_text(encoding="utf-8") == text  # the backup
    assert j.read_text(encoding="utf-8") == GOOD[0] + "\n"


def test_repl_commands_in_a_journal_are_never_run(tmp_path: Path) -> None:
    j = tmp_path / "j.sim-journal"
    target = tmp_path / "written-by-journal.trace"
    text = f"{GOOD[0]}\nsave {target}\n{GOOD[1]}\n"
    j.write_text(text, encoding="utf-8")
    r = _resume(j)
    assert r.exit_code == 1 and "not an operation" in r.stderr
    assert not target.exists() and j.read_text(encoding="utf-8") == text
    j.write_text(f"{GOOD[0]}\n{GOOD[1]}\nundo\n", encoding="utf-8")
    r = _resume(j)
    assert r.exit_code == 1 and ":3:" in r.stderr


def test_torn_journals_are_reported(tmp_path: Path) -> None:
    j = tmp_path / "j.sim-journal"
    # a last line torn mid-write: its prefix is a different, valid operation
    j.write_bytes(("\n".join(GOOD[:2]) + "\n" + 'modify GoTo[1] level="L').encode())
    r = _resume(j)
    assert r.exit_code == 1 and ":3:" in r.stderr and "torn" in r.stderr
    assert "--upto 2" in r.stderr
    # torn inside a UTF-8 character
    j.write_bytes((GOOD[0] + "\n").encode() + 'modify GoTo[1] level="é"\n'.encode()[:-3]
                  + b"\n")
    r = _resume(j)
    assert r.exit_code == 1 and ":2:" in r.stderr and "UTF-8" in r.stderr
    assert "Traceback" not in r.output + r.stderr


def test_journal_paths_that_are_not_files_are_usage_errors(tmp_path: Path) -> None:
    for where in (str(tmp_path), "/dev/zero"):
        for extra in ((), ("--resume",)):
            r = CliRunner().invoke(cli, ["sim", MODEL, "--journal", where, *extra],
                                   input="history\n")
            assert r.exit_code == 2, (where, extra, r.output)
            assert "internal error" not in r.output + r.stderr


def test_a_second_session_gets_its_own_journal(tmp_path: Path) -> None:
    from gmodsctl.sim.journal import Lock

    j = tmp_path / "j.sim-journal"
    j.write_text(GOOD[0] + "\n", encoding="utf-8")
    first = Lock(j)
    assert first.acquire() is None
    try:
        r = CliRunner().invoke(cli, ["sim", MODEL, "--journal", str(j)], input=GOOD[0] + "\n")
        assert r.exit_code == 0, r.output
        assert "in use by another session" in r.stderr and "j-2.sim-journal" in r.stderr
        assert (tmp_path / "j-2.sim-journal").read_text(encoding="utf-8") == GOOD[0] + "\n"
        assert j.read_text(encoding="utf-8") == GOOD[0] + "\n"   # the other's, untouched
        r = _resume(j)
        assert r.exit_code == 2 and "in use" in r.stderr
    finally:
        first.release()
