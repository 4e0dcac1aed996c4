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

from click.testing import CliRunner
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
