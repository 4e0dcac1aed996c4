"""``gmodsctl verify`` through click's runner: exit codes, counterexample files, JSON,
--explain, trace mode."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from gmodsctl.cli import cli
from tests.conftest import ROOT

FIG = str(ROOT / "examples/errata/fig525.gmods")


def invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.output


def test_specs_are_proved(in_root: Path) -> None:
    code, out = invoke("verify", "specs/")
    assert code == 0, out
    assert out.count("PROVED    C5.3") == 6 and "VIOLATED" not in out and "UNKNOWN" not in out


def test_counterexample_file_replays(tmp_path: Path) -> None:
    cx = tmp_path / "deep" / "cx.trace"
    code, out = invoke("verify", "--semantics", "flat", "--counterexample", str(cx), FIG)
    assert code == 1 and "VIOLATED  C5.3" in out
    text = cx.read_text()
    assert text.splitlines()[-1] == "expect constraints hold"
    assert "semantics flat" in text and '"v1"' in text
    code, out = invoke("run", str(cx))
    assert code == 1 and "C5.3 violated at G3[1].k1" in out
    code, out = invoke("run", "--no-check-constraints", str(cx))
    assert code == 1 and "step 4 failed" in out   # the final expect fails


def test_json_lists_every_obligation(in_root: Path) -> None:
    code, out = invoke("verify", "--format", "json", "specs/recon.gmods")
    doc = json.loads(out)
    (f,) = doc["files"]
    assert code == 0 and f["counts"]["violated"] == 0
    kinds = {o["kind"] for o in f["obligations"]}
    assert kinds == {"C5.1", "induction", "czm"}
    ops = {o["operation"] for o in f["obligations"] if o["kind"] == "induction"}
    assert {"modify-self", "modify-parent", "modify-ancestor"} <= ops
    assert any(o.startswith("create by") for o in ops)


def test_explain_shows_assumptions(in_root: Path) -> None:
    code, out = invoke("verify", "--explain", "specs/search.gmods")
    assert code == 0 and "(assumed: C5.2(P)" in out and "CzM   role Searcher" in out


def test_trace_mode(tmp_path: Path, in_root: Path) -> None:
    code, out = invoke("verify", "--trace", "examples/errata/fig525.trace")
    assert code == 0 and "hold after all" in out
    bad = tmp_path / "b.trace"
    bad.write_text(f'model "{FIG}"\nsemantics no-propagation\nstart k1="a"\n'
                   'modify G0[1] k1="b"\nexpect constraints hold\n')
    code, out = invoke("verify", "--trace", str(bad))
    assert code == 1 and f"{bad}:4: step 2" in out and "C5.3" in out


def test_usage_errors() -> None:
    assert invoke("verify")[0] == 2
    assert invoke("verify", "--semantics", "nonsense", FIG)[0] == 2
    assert invoke("verify", "--depth", "0", FIG)[0] == 2


def test_bmc_always_cross_checks_a_proved_model(in_root: Path) -> None:
    code, out = invoke("verify", "--bmc", "always", "--bmc-budget", "5", "specs/search.gmods")
    assert code == 0 and "complete to depth 6 of 6" in out and "no counterexample" in out


def test_an_unreachable_scheduler_is_a_usage_error_before_any_work() -> None:
    result = CliRunner().invoke(cli, ["verify", str(ROOT / "specs/search.gmods"),
                                      "--scheduler", "foo://nowhere"])
    assert result.exit_code == 2
    assert "cannot reach the Dask scheduler foo://nowhere" in result.output
    assert "Traceback" not in result.output and "verify specs" not in result.output
