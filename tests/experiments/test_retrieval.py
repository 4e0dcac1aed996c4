"""§4.5 in miniature: the simulation reproduces the worked example's progress model,
perfect agents bound the others, and the CLI writes its outputs."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from gmodsctl.cli import cli
from gmodsctl.experiments.retrieval_run import simulate, tasks_for
from gmodsctl.parse import parse_model_file
from tests.conftest import ROOT

M = parse_model_file(ROOT / "specs/retrieval.gmods")


def test_perfect_agents_are_a_lower_bound() -> None:
    for seed in range(3):
        ts = tasks_for(5, seed)
        perfect = simulate(M, ts, "exact", perfect=True, seed=seed)
        assert perfect <= simulate(M, ts, "exact", seed=seed)
        assert perfect <= simulate(M, ts, "brute-force-omacs", seed=seed)


def test_same_seed_same_completion_times() -> None:
    ts = tasks_for(5, 4)
    assert simulate(M, ts, "exact", seed=4) == simulate(M, ts, "exact", seed=4)


def test_cli_writes_csv_and_plots(tmp_path: Path) -> None:
    result = CliRunner().invoke(cli, ["experiment", "retrieval", "--runs", "1", "--tasks",
                                      "5:5", "--workers", "1", "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    text = (tmp_path / "retrieval.csv").read_text()
    assert "tasks,allocator,mean_completion,sd,runs" in text and "5,czm," in text
    assert (tmp_path / "retrieval.png").stat().st_size > 1000


def test_the_two_readings_of_phi_differ_and_are_recorded(tmp_path: Path) -> None:
    """Eq. 4.29's Φ: whole assignment sets (default) or the batch alone; the CSV says
    which, and the OMACS completion times differ while CzM's do not."""
    rows = {}
    for phi in ("whole", "batch"):
        out = tmp_path / phi
        result = CliRunner().invoke(cli, ["experiment", "retrieval", "--runs", "2", "--tasks",
                                          "10:10", "--workers", "1", "--omacs-phi", phi,
                                          "-o", str(out)])
        assert result.exit_code == 0, result.output
        text = (out / "retrieval.csv").read_text()
        suffix = "-batch" if phi == "batch" else ""
        assert f"# omacs: brute-force-omacs{suffix}\n" in text
        rows[phi] = {line.split(",")[1]: line for line in text.splitlines()
                     if line.startswith("10,")}
    assert rows["whole"]["czm"] == rows["batch"]["czm"]
    assert rows["whole"]["omacs"] != rows["batch"]["omacs"]
