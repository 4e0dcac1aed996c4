"""§5.3.1.1: the supervisor's reassignment shortens the search, and the generated trace
replays under `gmodsctl run`."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from gmodsctl.cli import cli
from gmodsctl.experiments.search import Params, simulate


def test_reassignment_improves_like_the_thesis() -> None:
    p = Params()
    without, with_ = simulate(p, False), simulate(p, True)
    assert with_.turns < without.turns
    assert abs(with_.turns / without.turns - 1681 / 2590) < 0.05
    counts = [sum(1 for x in with_.searched if x[1] == a) for a in ("agent1", "agent2",
                                                                    "agent3")]
    assert counts == [12, 12, 6]          # as in Fig. 5.20
    assert [sum(1 for x in without.searched if x[1] == a) for a in ("agent1", "agent2",
                                                                    "agent3")] == [10, 10, 10]


def test_trace_replays(tmp_path: Path) -> None:
    out = tmp_path / "res"
    result = CliRunner().invoke(cli, ["experiment", "search", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert (out / "search-progress.png").stat().st_size > 1000
    run = CliRunner().invoke(cli, ["run", "--log", "none", str(out / "search.trace")])
    assert run.exit_code == 0, run.output
    assert "unassign agent3" in (out / "search.trace").read_text()


def test_an_earlier_run_is_not_overwritten_without_a_word(tmp_path: Path) -> None:
    """(issue 28) -o into a folder holding an earlier run: refused unless --force."""
    out = tmp_path / "out"
    first = CliRunner().invoke(cli, ["experiment", "search", "-o", str(out)])
    assert first.exit_code == 0, first.output
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    again = CliRunner().invoke(cli, ["experiment", "search", "-o", str(out), "--slow", "3"])
    assert again.exit_code == 2 and "earlier run" in again.output and "--force" in again.output
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    forced = CliRunner().invoke(cli, ["experiment", "search", "-o", str(out), "--slow", "3",
                                      "--force"])
    assert forced.exit_code == 0, forced.output
    for sub in (["retrieval", "--runs", "1", "--tasks", "5:5", "--workers", "1"],
                ["cms", "--runs", "2", "--papers", "40:40", "--workers", "1"]):
        r = CliRunner().invoke(cli, ["experiment", *sub, "-o", str(out)])
        assert r.exit_code == 2 and "earlier run" in r.output, (sub, r.output)
