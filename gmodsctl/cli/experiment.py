"""``gmodsctl experiment``: reproduce the thesis's evaluations."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from gmodsctl.cli.common import UsageFailure


@click.group()
def experiment() -> None:
    """Reproduce the thesis's evaluations (docs/experiments.md)."""


def _range(text: str) -> tuple[int, int]:
    try:
        lo, _, hi = text.partition(":")
        a, b = int(lo), int(hi or lo)
    except ValueError:
        raise UsageFailure(f"--papers takes LOW:HIGH, not {text!r}") from None
    if not 40 <= a <= b:
        raise UsageFailure("--papers needs 40 <= LOW <= HIGH (40 papers are accepted)")
    return a, b


@experiment.command()
@click.option("--section", type=click.Choice(["4.4.3", "4.4.4"]), default="4.4.3",
              show_default=True)
@click.option("--runs", type=int, default=200, show_default=True,
              help="Runs per paper count (the thesis: 10,000).")
@click.option("--papers", default="40:120", show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("-o", "--output", "out", type=click.Path(), default="results", show_default=True)
@click.option("--workers", type=int, default=None, help="Local processes (default: cores).")
@click.option("--scheduler", default=None, help="A Dask scheduler, e.g. tcp://host:8786.")
@click.option("--resume", is_flag=True, help="Keep finished paper counts of an earlier run.")
@click.option("--chunk", type=int, default=500, show_default=True, help="Runs per unit.")
@click.option("--no-plots", is_flag=True)
def cms(section: str, runs: int, papers: str, seed: int, out: str, workers: int | None,
        scheduler: str | None, resume: bool, chunk: int, no_plots: bool) -> None:
    """The CMS evaluation of §4.4 (Figs. 4.4-4.9)."""
    from gmodsctl.experiments.cms_run import experiment as run

    if runs < 2 or chunk < 1:
        raise UsageFailure("--runs must be at least 2 and --chunk at least 1")
    command = "gmodsctl " + " ".join(sys.argv[1:])
    try:
        result = run(section, _range(papers), runs, seed, Path(out), workers, scheduler,
                     resume, chunk, command, click.echo, plots=not no_plots)
    except KeyboardInterrupt:
        click.echo("interrupted: finished paper counts are kept (use --resume)", err=True)
        raise SystemExit(130) from None
    for line in result.interest:
        click.echo(line)
    for f in result.files:
        click.echo(f"wrote {f}")


@experiment.command()
@click.option("-o", "--output", "out", type=click.Path(), default="results", show_default=True)
@click.option("--move", type=int, default=10, show_default=True,
              help="Turns for a step between neighbouring rooms.")
@click.option("--search", "search_cost", type=int, default=60, show_default=True,
              help="Turns to search a room.")
@click.option("--slow", type=int, default=2, show_default=True,
              help="How many times longer the slow agent takes.")
def search(out: str, move: int, search_cost: int, slow: int) -> None:
    """The search reassignment of §5.3.1.1 (Figs. 5.15-5.20)."""
    import json
    import os

    from gmodsctl import __version__
    from gmodsctl.experiments.runner import atomic_write
    from gmodsctl.experiments.search import Params, plot, simulate, trace_text

    if min(move, search_cost, slow) < 1:
        raise UsageFailure("--move, --search and --slow must be positive")
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    params = Params(move, search_cost, slow)
    without, with_ = simulate(params, False), simulate(params, True)
    spec = Path(__file__).resolve().parent.parent.parent / "specs" / "search.gmods"
    if not spec.is_file():
        spec = Path("specs/search.gmods").resolve()
    rel = Path(os.path.relpath(spec, d.resolve())).as_posix()
    atomic_write(d / "search.trace", trace_text(with_, rel))
    plot(without, with_, str(d / "search-progress.png"), str(d / "search-progress.svg"))
    per_agent = {a: sum(1 for x in with_.searched if x[1] == a)
                 for a in ("agent1", "agent2", "agent3")}
    doc = {"command": "gmodsctl " + " ".join(sys.argv[1:]), "version": __version__,
           "params": params.__dict__, "turns_without": without.turns,
           "turns_with": with_.turns, "ratio": with_.turns / without.turns,
           "rooms_per_agent_with": per_agent,
           "thesis": {"turns_without": 2590, "turns_with": 1681, "ratio": 1681 / 2590}}
    atomic_write(d / "search.json", json.dumps(doc, indent=2))
    click.echo(f"without intervention: {without.turns} turns; with the supervisor's "
               f"reassignment: {with_.turns} turns (ratio {with_.turns / without.turns:.3f}; "
               f"the thesis: 2590 and 1681, ratio {1681 / 2590:.3f})")
    click.echo("rooms searched: " + ", ".join(f"{a} {n}" for a, n in per_agent.items()))
    for name in ("search.trace", "search-progress.png", "search-progress.svg", "search.json"):
        click.echo(f"wrote {d / name}")
