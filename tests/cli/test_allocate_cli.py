"""``gmodsctl allocate`` through click's runner."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from gmodsctl.cli import cli


def invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.output


def test_emergency_lookahead_chooses_stan(in_root: Path) -> None:
    code, out = invoke("allocate", "--algorithm", "lookahead", "--explain",
                       "specs/emergency.gmods")
    assert code == 0
    assert "nobody can achieve SurveyArea[2] (area=A2) at first" in out
    assert "giving SurveyArea[3] (area=A3) to rob (rob gains sham = 1) leaves SurveyArea[2] " \
           "(area=A2) impossible for good" in out
    assert "to stan (stan gains sham = 1) makes SurveyArea[2] (area=A2) possible afterwards " \
           "for stan" in out
    assert any(line.startswith("stan ") and "SurveyArea[3]" in line for line in out.splitlines())


def test_table_2_3(in_root: Path) -> None:
    code, out = invoke("allocate", "--algorithm", "lookahead", "--explain", "--format", "json",
                       "specs/emergency.gmods")
    doc = json.loads(out)
    can: dict[str, set[str]] = {}
    for goal, cands in doc["candidates"].items():
        if goal.startswith(("SurveyArea", "HazardsID")):
            for c in cands:
                if c["goodness"] > 0:
                    can.setdefault(c["agent"], set()).add(goal)
    assert can == {"john": {"SurveyArea[1]", "SurveyArea[4]"},
                   "rob": {"SurveyArea[1]", "SurveyArea[3]", "SurveyArea[4]", "HazardsID[1]"},
                   "stan": {"SurveyArea[1]", "SurveyArea[3]", "SurveyArea[4]", "HazardsID[1]"}}


def test_allocate_from_trace_and_errors(in_root: Path) -> None:
    code, out = invoke("allocate", "--trace", "examples/precedes/chain.trace",
                       "examples/precedes/precedes.gmods")
    assert code == 0 and "objective" in out
    assert invoke("allocate", "specs/recon.gmods")[0] == 2   # root has parameters
    code, out = invoke("allocate", "--policy", "bogus", "specs/emergency.gmods")
    assert code == 2 and "unknown policy" in out


def test_exact_reports_nodes_and_gap(in_root: Path, tmp_path: Path) -> None:
    """The 20 tasks of examples/retrieval/twenty-tasks.trace, allocated by the CLI."""
    lines = (in_root / "examples/retrieval/twenty-tasks.trace").read_text().splitlines()
    setup = [x.replace('"../../specs/', f'"{in_root}/specs/') for x in lines
             if not x.startswith(("allocate", "expect", "//"))]
    trace = tmp_path / "setup.trace"
    trace.write_text("\n".join(setup) + "\n")
    code, out = invoke("allocate", "--trace", str(trace), "--algorithm", "exact",
                       "--format", "json", "specs/retrieval.gmods")
    assert code == 0
    doc = json.loads(out)
    assert len(doc["assignments"]) == 20
    assert doc["search"]["proved_optimal"] and doc["search"]["gap"] == 0
    assert doc["search"]["nodes"] > 0 and doc["search"]["pool_agents"] == 2
    code, out = invoke("allocate", "--trace", str(trace), "--algorithm", "exact",
                       "specs/retrieval.gmods")
    assert code == 0 and "gap 0" in out and "Retrieve[11] (task=r11, distance=10)" in out
