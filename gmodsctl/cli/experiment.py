"""``gmodsctl experiment``: reproduce the thesis's evaluations."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from gmodsctl.cli.common import UsageFailure
from gmodsctl.semantics.readings import ALL


@click.group()
def experiment() -> None:
    """Reproduce the thesis's evaluations (docs/experiments.md).

    Exit 0: results written; 2: usage errors; 130: interrupted (finished parts are kept).
    """


def _range(text: str) -> tuple[int, int]:
    try:
        lo, _, hi = text.partition(":")
        a, b = int(lo), int(hi or lo)
    except ValueError:
        raise UsageFailure(f"--papers takes LOW:HIGH, not {text!r}") from None
    if not 40 <= a <= b:
        raise UsageFailure("--papers needs 40 <= LOW <= HIGH (40 papers are accepted)")
    return a, b


def guard_output(out: Path, allowed: bool, how: str) -> None:
    """An output folder that holds an earlier run is refused unless the user said so
    (issue 28: it was overwritten without a word); say what is there."""
    if out.exists() and not out.is_dir():
        raise UsageFailure(f"-o {out} is a file, not a folder")
    if allowed or not out.is_dir():
        return
    entries = sorted(p.name for p in out.iterdir())
    if not entries:
        return
    what = ""
    manifest = out / "manifest.json"
    if manifest.is_file():
        import json
        try:
            doc = json.loads(manifest.read_text(encoding="utf-8"))
            what = f" (manifest.json: `{doc.get('command', '?')}`)" \
                if isinstance(doc, dict) else ""
        except (OSError, ValueError):
            what = ""
    shown = ", ".join(entries[:5]) + (f" and {len(entries) - 5} more" if len(entries) > 5
                                      else "")
    raise UsageFailure(f"{out} holds an earlier run{what}: {shown}; use {how} to overwrite "
                       "it, or choose another -o")


@experiment.command()
@click.option("--section", type=click.Choice(["4.4.3", "4.4.4"]), default="4.4.3",
              show_default=True, help="§4.4.3 (equal reviewers) or §4.4.4 (Table 4.2's).")
@click.option("--runs", type=int, default=200, show_default=True,
              help="Runs per paper count (the thesis: 10,000).")
@click.option("--papers", default="40:120", show_default=True,
              help="Paper counts LO:HI, one experiment each.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed of every random choice (same seed, same bytes).")
@click.option("-o", "--output", "out", type=click.Path(), default="results", show_default=True,
              help="Folder for the CSV, plots and manifest.json.")
@click.option("--workers", type=int, default=None, help="Local processes (default: cores).")
@click.option("--scheduler", default=None, help="A Dask scheduler, e.g. tcp://host:8786.")
@click.option("--resume", is_flag=True, help="Keep finished paper counts of an earlier run.")
@click.option("--force", is_flag=True, help="Overwrite an earlier run in the output folder.")
@click.option("--chunk", type=int, default=500, show_default=True, help="Runs per unit.")
@click.option("--no-plots", is_flag=True, help="Write the CSV only.")
@click.option("--paper-mix", default="1:1:1", show_default=True, metavar="P:S:F",
              help="Weights of poster, short and full papers (the thesis gives no mix).")
def cms(section: str, runs: int, papers: str, seed: int, out: str, workers: int | None,
        scheduler: str | None, resume: bool, force: bool, chunk: int, no_plots: bool,
        paper_mix: str = "1:1:1") -> None:
    """The CMS evaluation of §4.4 (Figs. 4.4-4.9)."""
    guard_output(Path(out), resume or force, "--resume to continue it or --force")
    from gmodsctl.experiments.cms import parse_mix
    from gmodsctl.experiments.cms_run import experiment as run

    if runs < 2 or chunk < 1:
        raise UsageFailure("--runs must be at least 2 and --chunk at least 1")
    try:
        mix = parse_mix(paper_mix)
    except ValueError as err:
        raise UsageFailure(str(err)) from None
    command = "gmodsctl " + " ".join(sys.argv[1:])
    try:
        result = run(section, _range(papers), runs, seed, Path(out), workers, scheduler,
                     resume, chunk, command, click.echo, plots=not no_plots, mix=mix)
    except KeyboardInterrupt:
        click.echo("interrupted: finished paper counts are kept (use --resume)", err=True)
        raise SystemExit(130) from None
    for line in result.interest:
        click.echo(line)
    from gmodsctl.experiments.cms import model_path as cms_model
    from gmodsctl.experiments.runner import write_manifest

    result.files.append(write_manifest(
        Path(out), "cms", command, seed, cms_model(), {"section": section, "runs": runs,
                                                       "papers": papers, "chunk": chunk,
                                                       "paper_mix": paper_mix},
        list(result.files)))
    for f in result.files:
        click.echo(f"wrote {f}")


@experiment.command()
@click.option("-o", "--output", "out", type=click.Path(), default="results", show_default=True,
              help="Folder for the results and manifest.json.")
@click.option("--move", type=int, default=10, show_default=True,
              help="Turns for a step between neighbouring rooms.")
@click.option("--search", "search_cost", type=int, default=60, show_default=True,
              help="Turns to search a room.")
@click.option("--slow", type=int, default=2, show_default=True,
              help="How many times longer the slow agent takes.")
@click.option("--deal", type=click.Choice(["blocks", "interleaved"]), default="blocks",
              show_default=True,
              help="How the thirty rooms are dealt: ten adjacent rooms each, or round "
                   "robin along the corridor (the reading that gives Figs. 5.17-5.19).")
@click.option("--force", is_flag=True, help="Overwrite an earlier run in the output folder.")
def search(out: str, move: int, search_cost: int, slow: int, deal: str = "blocks",
           force: bool = False) -> None:
    """The search reassignment of §5.3.1.1 (Figs. 5.15-5.20)."""
    guard_output(Path(out), force, "--force")
    import json
    import os

    from gmodsctl import __version__
    from gmodsctl.experiments.runner import atomic_write
    from gmodsctl.experiments.search import Params, milestones, plot, simulate, trace_text

    if min(move, search_cost, slow) < 1:
        raise UsageFailure("--move, --search and --slow must be positive")
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    params = Params(move, search_cost, slow, deal=deal)
    without, with_ = simulate(params, False), simulate(params, True)
    ms = milestones(without, with_, params)
    spec = Path(__file__).resolve().parent.parent.parent / "specs" / "search.gmods"
    if not spec.is_file():
        spec = Path("specs/search.gmods").resolve()
    rel = Path(os.path.relpath(spec, d.resolve())).as_posix()
    atomic_write(d / "search.trace", trace_text(with_, rel, params))
    plot(without, with_, str(d / "search-progress.png"), str(d / "search-progress.svg"))
    per_agent = {a: sum(1 for x in with_.searched if x[1] == a)
                 for a in ("agent1", "agent2", "agent3")}
    from gmodsctl.experiments.cms import model_hash

    doc = {"command": "gmodsctl " + " ".join(sys.argv[1:]), "version": __version__,
           "seed": None, "model_sha256": model_hash(spec),
           "params": params.__dict__, "turns_without": without.turns,
           "turns_with": with_.turns, "ratio": with_.turns / without.turns,
           "rooms_per_agent_with": per_agent,
           "milestones": {"slow_done_when_fast_did_five": ms.slow_done_at_half,
                          "slow_left_when_fast_idle": ms.slow_left_when_idle,
                          "slow_kept_after_reassignment": ms.slow_kept},
           "thesis": {"turns_without": 2590, "turns_with": 1681, "ratio": 1681 / 2590,
                      "milestones": {"slow_done_when_fast_did_five": 2,
                                     "slow_left_when_fast_idle": 5,
                                     "slow_kept_after_reassignment": 1}}}
    atomic_write(d / "search.json", json.dumps(doc, indent=2))
    click.echo(f"without intervention: {without.turns} turns; with the supervisor's "
               f"reassignment: {with_.turns} turns (ratio {with_.turns / without.turns:.3f}; "
               f"the thesis: 2590 and 1681, ratio {1681 / 2590:.3f})")
    click.echo("rooms searched: " + ", ".join(f"{a} {n}" for a, n in per_agent.items()))
    click.echo(f"the slow agent: {ms.slow_done_at_half} rooms done when the others have "
               f"done five (Fig. 5.17, the thesis 2), {ms.slow_left_when_idle} left when "
               f"they go idle (Fig. 5.18, the thesis 5), {ms.slow_kept} kept after the "
               "reassignment (Fig. 5.19, the thesis 1)")
    from gmodsctl.experiments.runner import write_manifest

    names = ["search.trace", "search-progress.png", "search-progress.svg", "search.json"]
    write_manifest(d, "search", str(doc["command"]), None, spec, dict(params.__dict__),
                   [d / n for n in names])
    for name in [*names, "manifest.json"]:
        click.echo(f"wrote {d / name}")


@experiment.command()
@click.option("--runs", type=int, default=3, show_default=True,
              help="Runs per task count (the thesis: 1,000).")
@click.option("--tasks", default="5:30", show_default=True,
              help="LOW:HIGH retrieval tasks, in steps of 5 (the thesis: 5:50).")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed of every random choice (same seed, same bytes).")
@click.option("-o", "--output", "out", type=click.Path(), default="results", show_default=True,
              help="Folder for the results and manifest.json.")
@click.option("--workers", type=int, default=None, help="Local processes (default: cores).")
@click.option("--scheduler", default=None, help="A Dask scheduler, e.g. tcp://host:8786.")
@click.option("--omacs-phi", type=click.Choice(["whole", "batch"]), default="whole",
              show_default=True,
              help="Eq. 4.29's Φ: the agents' whole assignment sets, or the new batch "
                   "alone (docs/allocation.md).")
@click.option("--relays", type=float, default=0.5, show_default=True,
              help="Relay tasks per retrieval task (the thesis does not say).")
@click.option("--queueing", type=click.Choice(["serial", "concurrent"]), default="serial",
              show_default=True,
              help="serial: an agent's retrieval tasks one at a time; concurrent: all at "
                   "once, slowed by the over-100 % workload term (Eq. 4.30's charge).")
@click.option("--ties", type=click.Choice(["fixed", "fresh"]), default="fixed",
              show_default=True,
              help="Tie-breaking agent order: one per run, or a new one per allocation "
                   "(both seeded).")
@click.option("--semantics", "sem_name", type=click.Choice(list(ALL)), default="corrected",
              show_default=True,
              help="The reading the goal engine runs under (gmods-2.1.02: as the GMoDS "
                   "runtime; docs/compatibility.md).")
@click.option("--force", is_flag=True, help="Overwrite an earlier run in the output folder.")
def retrieval(runs: int, tasks: str, seed: int, out: str, workers: int | None,
              scheduler: str | None, omacs_phi: str, relays: float = 0.5,
              queueing: str = "serial", ties: str = "fixed", force: bool = False,
              sem_name: str = "corrected") -> None:
    """The retrieval evaluation of §4.5 (Figs. 4.13-4.15)."""
    guard_output(Path(out), force, "--force")
    from gmodsctl.experiments.retrieval_run import RetrievalSetup
    from gmodsctl.experiments.retrieval_run import experiment as run

    try:
        lo, _, hi = tasks.partition(":")
        counts = list(range(int(lo), int(hi or lo) + 1, 5))
    except ValueError:
        raise UsageFailure(f"--tasks takes LOW:HIGH, not {tasks!r}") from None
    if not counts or runs < 1:
        raise UsageFailure("give at least one task count and one run")
    if relays < 0:
        raise UsageFailure("--relays must be 0 or more")
    files = run(counts, runs, seed, Path(out), workers, scheduler, omacs_phi,
                RetrievalSetup(relays, queueing, ties, sem_name),
                f"gmodsctl {' '.join(sys.argv[1:])}",
                tasks, click.echo)
    for f in files:
        click.echo(f"wrote {f}")
