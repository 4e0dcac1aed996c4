"""docs/errata.md, §2.2 vs Table 2.2: surveying A2 needs "at least a Sergeant" in the
prose and "At least Lieutenant" in the table. The chapter's argument - send Stan (the
Lieutenant) to A3 so that he gains SHAM and can then survey A2 - holds under the table;
under the prose the lookahead sends Rob (a Sergeant), who can then survey A2 too."""

from __future__ import annotations

from click.testing import CliRunner

from gmodsctl.cli import cli
from tests.conftest import ROOT

TABLE = 'table min_rank = { "A1": 1, "A2": 3, "A3": 2, "A4": 1 }'


def _plan(text: str, tmp: object) -> str:
    from pathlib import Path

    path = Path(str(tmp)) / "emergency.gmods"
    path.write_text(text)
    r = CliRunner().invoke(cli, ["allocate", str(path), "--algorithm", "lookahead",
                                 "--explain"])
    assert r.exit_code == 0, r.output
    return r.output


def test_the_argument_needs_the_table(tmp_path: object) -> None:
    spec = (ROOT / "specs/emergency.gmods").read_text()
    assert TABLE in spec
    table = _plan(spec, tmp_path)
    prose = _plan(spec.replace(TABLE, TABLE.replace('"A2": 3', '"A2": 2')), tmp_path)
    assert "stan           Surveyor             SurveyArea[3] (area=A3)" in table
    assert "SurveyArea[2] -> stan" in table
    assert "rob            Surveyor             SurveyArea[3] (area=A3)" in prose
    assert "SurveyArea[2] -> rob" in prose
