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


def test_setup_choices_change_the_run_and_are_recorded(tmp_path: Path) -> None:
    """--relays, --queueing and --ties (issue 17): each is in the CSV header and the
    manifest, and each changes what is simulated."""
    from gmodsctl.experiments.retrieval_run import RetrievalSetup

    assert sum(t.kind == "Relay" for t in tasks_for(10, 1, 2.0)) == 20
    assert sum(t.kind == "Relay" for t in tasks_for(10, 1)) == 5
    assert sum(t.kind == "Relay" for t in tasks_for(10, 1, 0.0)) == 0
    ts = tasks_for(10, 3)
    serial = simulate(M, ts, "exact", seed=3)
    concurrent = simulate(M, ts, "exact", seed=3, setup=RetrievalSetup(queueing="concurrent"))
    assert concurrent != serial
    ties = {simulate(M, tasks_for(15, s), "brute-force-omacs", seed=s,
                     setup=RetrievalSetup(ties=t)) for s in range(4) for t in ("fixed",)}
    fresh = {simulate(M, tasks_for(15, s), "brute-force-omacs", seed=s,
                      setup=RetrievalSetup(ties="fresh")) for s in range(4)}
    assert ties != fresh
    result = CliRunner().invoke(cli, ["experiment", "retrieval", "--runs", "1", "--tasks",
                                      "5:5", "--workers", "1", "--relays", "2", "--queueing",
                                      "concurrent", "--ties", "fresh", "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    text = (tmp_path / "retrieval.csv").read_text()
    assert "# setup: relays 2 per retrieval, queueing concurrent, ties fresh\n" in text
    manifest = (tmp_path / "manifest.json").read_text()
    assert '"queueing": "concurrent"' in manifest and '"relays": 2.0' in manifest
    bad = CliRunner().invoke(cli, ["experiment", "retrieval", "--relays", "-1"])
    assert bad.exit_code == 2 and "--relays" in bad.output


def test_the_gmods_runtime_reading_runs_and_gives_the_same_times(tmp_path: Path) -> None:
    """--semantics gmods-2.1.02 (issue 25): the run raises events with all their keys and
    achieves leaves only, so no documented difference applies - the same completion
    times - and the reading is recorded where a default run records nothing."""
    from gmodsctl.experiments.retrieval_run import RetrievalSetup

    runtime = RetrievalSetup(semantics="gmods-2.1.02")
    for s in range(3):
        ts = tasks_for(10, s)
        assert simulate(M, ts, "exact", seed=s, setup=runtime) == \
            simulate(M, ts, "exact", seed=s)
    res = CliRunner().invoke(cli, ["experiment", "retrieval", "--runs", "1", "--tasks", "5:5",
                                   "--semantics", "gmods-2.1.02", "-o", str(tmp_path)])
    assert res.exit_code == 0, res.output
    csv = next(tmp_path.rglob("retrieval.csv")).read_text(encoding="utf-8")
    assert "semantics gmods-2.1.02" in csv
    default = tmp_path / "default"
    res = CliRunner().invoke(cli, ["experiment", "retrieval", "--runs", "1", "--tasks", "5:5",
                                   "-o", str(default)])
    assert "semantics" not in next(default.rglob("retrieval.csv")).read_text(encoding="utf-8")
