"""``gmodsctl run`` through click's runner."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from gmodsctl.cli import cli
from tests.conftest import ROOT


def invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.output


def write(tmp_path: Path, body: str) -> Path:
    f = tmp_path / "t.trace"
    f.write_text(f'model "{ROOT}/specs/recon.gmods"\n' + body)
    return f


START = 'start points="p", location="l", level="MEDIUM", formation="WEDGE"\n'


def test_run_passes_and_prints_log(in_root: Path) -> None:
    code, out = invoke("run", "examples/recon/level-change.trace")
    assert code == 0
    assert "affected LeadMove[1], AlphaMove[1], BetaMove[1], GammaMove[1]" in out
    assert "24 steps: 24 passed, 0 failed (semantics corrected)" in out


def test_failed_expect_names_line_and_actual(tmp_path: Path) -> None:
    f = write(tmp_path, START + 'expect GoTo[1].level == "HIGH"\n')
    code, out = invoke("run", str(f))
    assert code == 1
    assert f"{f}:3: step 2 failed: GoTo[1].level is 'MEDIUM'" in out


def test_refused_operation_exits_1(tmp_path: Path) -> None:
    f = write(tmp_path, START + 'modify GoTo[1] colour="red"\nexpect constraints hold\n')
    code, out = invoke("run", str(f))
    assert code == 1 and "refused: GoTo[1] has no key 'colour'" in out
    assert "2 steps: 1 passed, 1 failed" in out
    code, _ = invoke("run", "--lenient", str(f))
    assert code == 0


def test_jsonl_state_until(tmp_path: Path) -> None:
    f = write(tmp_path, START + 'event formed by LeadForm[1]\nmodify GoTo[1] level="LOW"\n')
    code, out = invoke("run", "--log", "jsonl", str(f))
    rows = [json.loads(line) for line in out.splitlines()]
    assert rows[-1]["record"] == "summary" and rows[-1]["failed"] == 0
    rows = rows[:-1]
    assert code == 0 and [r["step"] for r in rows] == [1, 2, 3]
    assert rows[0]["instances"][0] == {"id": "GoTo[1]", "spec": "GoTo", "parent": None,
                                       "state": "active", "values": {
                                           "points": "p", "location": "l",
                                           "level": "MEDIUM", "formation": "WEDGE"}}
    assert rows[2]["changed"]["LeadMove[1]"] == {"level": "LOW"}
    assert rows[2]["affected"][0] == "LeadForm[1]"
    code, out = invoke("run", "--log", "none", "--until", "1", "--state", "--format", "json",
                       str(f))
    doc = json.loads(out)
    assert {i["id"] for i in doc["instances"]} == {"GoTo[1]", "Form[1]", "LeadForm[1]",
                                                   "AlphaForm[1]", "BetaForm[1]",
                                                   "GammaForm[1]"}


def test_semantics_flag_changes_outcome(tmp_path: Path) -> None:
    f = write(tmp_path, START + 'modify GoTo[1] level="LOW"\nexpect constraints hold\n')
    assert invoke("run", str(f))[0] == 0
    code, out = invoke("run", "--semantics", "no-propagation", str(f))
    assert code == 1 and "C5.3 violated at Form[1].level" in out


def test_usage_and_syntax_errors(tmp_path: Path) -> None:
    assert invoke("run", str(tmp_path / "none.trace"))[0] == 2
    bad = tmp_path / "bad.trace"
    bad.write_text("start\nfrobnicate G[1]\n")
    code, out = invoke("run", str(bad))
    assert code == 1 and f"{bad}:2:1: error[syntax]" in out and "Traceback" not in out
    nomodel = tmp_path / "nomodel.trace"
    nomodel.write_text("start\n")
    code, out = invoke("run", str(nomodel))
    assert code == 2 and "names no model" in out


def test_run_sets_the_collector_for_a_long_run(in_root: Path) -> None:
    import gc

    from gmodsctl.trace.run import LONG_RUN_GC

    before = gc.get_threshold()
    try:
        gc.set_threshold(700, 10, 10)
        code, _ = invoke("run", "examples/recon/level-change.trace")
        assert code == 0
        assert gc.get_threshold() == LONG_RUN_GC
    finally:
        gc.set_threshold(*before)
