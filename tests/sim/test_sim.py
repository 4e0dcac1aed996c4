"""The simulator: script mode through the CLI, the session (undo/redo/save/load/journal),
completion, and the real REPL driven through prompt_toolkit's pipe input."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner
from prompt_toolkit.application import create_app_session
from prompt_toolkit.completion import CompleteEvent
from prompt_toolkit.document import Document
from prompt_toolkit.input import create_pipe_input
from prompt_toolkit.output import DummyOutput

from gmodsctl.cli import cli
from gmodsctl.parse import parse_model_file
from gmodsctl.sim.repl import SimCompleter, run_repl
from gmodsctl.sim.session import Session
from tests.conftest import ROOT

RECON = ROOT / "specs/recon.gmods"
START = 'start points="p", location="l", level="MEDIUM", formation="WEDGE"'


def session(tmp_path: Path) -> Session:
    return Session(parse_model_file(RECON), str(RECON), journal=tmp_path / "j.journal")


def test_script_mode_exit_codes(tmp_path: Path) -> None:
    args = ["sim", str(RECON), "--journal", str(tmp_path / "j")]
    ok = CliRunner().invoke(cli, args, input=f"{START}\nevent formed by LeadForm[1]\n"
                                             'expect LeadMove[1] is active\n')
    assert ok.exit_code == 0, ok.output
    bad = CliRunner().invoke(cli, args, input=f"{START}\nachieve Nothing[1]\n")
    assert bad.exit_code == 1 and "refused: no instance Nothing[1]" in bad.output


def test_undo_redo_and_refusals(tmp_path: Path) -> None:
    s = session(tmp_path)
    s.execute(START)
    s.execute("event formed by LeadForm[1]")
    before = s.engine.snapshot()
    assert not s.execute("modify GoTo[1] colour=\"x\"").ok
    assert s.engine.snapshot() == before                     # refused: nothing changed
    s.execute('modify GoTo[1] level="LOW"')
    assert s.engine.instances["LeadMove[1]"].values["level"] == "LOW"
    s.execute("undo 2")
    assert "LeadMove[1]" not in s.engine.instances
    s.execute("redo 2")
    assert s.engine.instances["LeadMove[1]"].values["level"] == "LOW"
    assert not s.execute("redo").ok
    assert "level=*LOW" in s.execute("show LeadMove[1]").text


def test_save_replays_and_journal_resumes(tmp_path: Path) -> None:
    s = session(tmp_path)
    for line in (START, "event formed by LeadForm[1]", 'modify GoTo[1] level="LOW"'):
        s.execute(line)
    s.execute("undo")
    out = tmp_path / "saved.trace"
    s.execute(f"save {out}")
    assert not s.dirty
    result = CliRunner().invoke(cli, ["run", str(out)])
    assert result.exit_code == 0 and "2 steps: 2 passed" in result.output
    journal = (tmp_path / "j.journal").read_text().splitlines()
    assert journal == [START, "event formed by LeadForm[1]"]      # the undo is journaled
    resumed = CliRunner().invoke(cli, ["sim", str(RECON), "--journal",
                                       str(tmp_path / "j.journal"), "--resume"],
                                 input="history\n")
    assert "resumed 2 operations" in resumed.output and "event formed" in resumed.output


def test_counterexample_opens_at_failing_step(tmp_path: Path) -> None:
    cx = tmp_path / "cx.trace"
    CliRunner().invoke(cli, ["verify", "--semantics", "no-propagation", "--counterexample",
                             str(cx), str(ROOT / "examples/errata/fig525.gmods")])
    result = CliRunner().invoke(cli, ["sim", str(ROOT / "examples/errata/fig525.gmods"),
                                      "--journal", str(tmp_path / "j"), "--trace", str(cx)],
                                input="check\n")
    assert "stopped at line" in result.output and "constraint violated" in result.output
    assert "C5.3" in result.output


def test_completion(tmp_path: Path) -> None:
    s = session(tmp_path)
    s.execute(START)
    c = SimCompleter(s)

    def complete(text: str) -> list[str]:
        return [x.text for x in c.get_completions(Document(text), CompleteEvent())]

    assert "modify" in complete("mo")
    assert complete("modify GoTo[1] le") == ["level="]
    assert "LeadForm[1]" in complete("achieve Lea")
    assert complete("event fo") == ["formed"]
    assert "red" in complete("assign r")


def test_repl_through_a_pipe(tmp_path: Path) -> None:
    s = session(tmp_path)
    printed: list[str] = []
    with create_pipe_input() as inp, create_app_session(input=inp, output=DummyOutput()):
        inp.send_text(START + "\r")
        inp.send_text("modify GoTo[1] lev")
        inp.send_text("\x03")                     # Ctrl-C cancels the half-typed line
        inp.send_text("show GoTo[1]\r")
        inp.send_text("\x04")                     # Ctrl-D: unsaved work, asks for a file
        inp.send_text(str(tmp_path / "bye.trace") + "\r")
        code = run_repl(s, None, input=inp, output=DummyOutput(), echo=printed.append)
    assert code == 0
    text = "\n".join(printed)
    assert "GoTo[1]  active" in text and "level=MEDIUM" in text
    assert len(s.ops) == 1                        # the cancelled modify never ran
    assert (tmp_path / "bye.trace").read_text().count("start") == 1


@pytest.mark.parametrize("fmt", ["dot", "mermaid"])
def test_render_instance_tree(fmt: str, in_root: Path) -> None:
    result = CliRunner().invoke(cli, ["render", "--format", fmt, "--trace",
                                      "examples/or-goals/one-child-wins.trace"])
    assert result.exit_code == 0
    assert "ByLand[1]" in result.output and ("obviated" in result.output)


def test_render_png_needs_graphviz_or_says_how(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                               in_root: Path) -> None:
    import shutil

    monkeypatch.setattr(shutil, "which", lambda _: None)
    result = CliRunner().invoke(cli, ["render", "--format", "png", "-o", str(tmp_path / "x.png"),
                                      "specs/ied.gmods"])
    assert result.exit_code == 2 and "apt-get install graphviz" in result.output
