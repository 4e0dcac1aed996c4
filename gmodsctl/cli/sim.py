"""``gmodsctl sim``: the interactive simulator (a script when stdin is not a terminal)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from gmodsctl.cli.common import UsageFailure, role_paths, roles_option
from gmodsctl.cli.run import load_model, read_trace, require_clean
from gmodsctl.semantics.readings import ALL, semantics
from gmodsctl.sim.session import Session


@click.command()
@click.argument("model_path", metavar="MODEL", type=click.Path())
@click.option("--trace", "trace_file", type=click.Path(), default=None,
              help="Start from a trace (a counterexample opens at its failing step).")
@click.option("--start", "start_values", default=None, metavar="k=v,...",
              help="Start the model with these root values.")
@click.option("--semantics", "sem_name", type=click.Choice(list(ALL)), default=None,
              help="Reading of the semantics (default: the trace's, else corrected).")
@click.option("--journal", type=click.Path(), default=None,
              help="Journal file (default: MODEL's name + .sim-journal in the current "
                   "folder).")
@click.option("--resume", is_flag=True, help="Replay the journal of an earlier session.")
@click.option("--history", "history_file", type=click.Path(), default=None,
              help="History file of the prompt (default ~/.gmodsctl_history).")
@roles_option
def sim(model_path: str, trace_file: str | None, start_values: str | None,
        sem_name: str | None, journal: str | None, resume: bool,
        history_file: str | None,
        roles: tuple[str, ...] = ()) -> None:
    """Simulate MODEL interactively: the trace operations plus show, agents, assignments,
    events, check, verify, undo, redo, save, load, history and help.

    With stdin not a terminal, commands are read as a script: no prompts.

    Exit 0: the session ended; 1: the model has errors, or (script) an operation was
    refused or an expect failed; 2: usage errors.
    """
    model = load_model(Path(model_path), role_paths(roles))
    require_clean(model, Path(model_path))
    trace = read_trace(trace_file) if trace_file else None
    sem = semantics(sem_name or (trace.semantics if trace else None) or "corrected")
    jpath = Path(journal) if journal else Path(Path(model_path).stem + ".sim-journal")
    prior = jpath.read_text(encoding="utf-8") if resume and jpath.exists() else ""
    if resume and not prior:
        raise UsageFailure(f"no journal to resume at {jpath}")
    if not resume and jpath.exists() and jpath.read_text(encoding="utf-8").strip():
        # never truncate an earlier session's journal: it may be the only copy of its work
        aside = _aside(jpath)
        jpath.replace(aside)
        n = sum(1 for line in aside.read_text(encoding="utf-8").splitlines() if line.strip())
        click.echo(f"an earlier journal at {jpath} holds {n} operations: moved it to {aside} "
                   f"(resume it with: gmodsctl sim {model_path} --journal {aside} --resume)",
                   err=True)
    session = Session(model, model_path, sem, None)  # no journaling while replaying it
    if prior:
        for line in prior.splitlines():
            session.execute(line)
    session.journal = jpath
    if prior:
        session._rewrite_journal()  # atomic: a kill now leaves the old or the new journal
        click.echo(f"resumed {len(session.ops)} operations from {jpath}")
    else:
        jpath.write_text("", encoding="utf-8")
    if trace is not None:
        click.echo(session.load_ops(trace).text)
    if start_values is not None:
        click.echo(session.execute("start " + start_values).text)
    if not sys.stdin.isatty():
        failed = False
        for line in sys.stdin:
            if line.strip() in ("quit", "exit"):
                break
            reply = session.execute(line)
            if reply.text:
                click.echo(reply.text)
            failed = failed or not reply.ok
        raise SystemExit(1 if failed else 0)
    from gmodsctl.sim.repl import run_repl

    hist = Path(history_file) if history_file else Path.home() / ".gmodsctl_history"
    raise SystemExit(run_repl(session, hist, echo=click.echo))


def _aside(path: Path) -> Path:
    """The first free ``NAME.1``, ``NAME.2``, ... beside ``path``."""
    n = 1
    while path.with_name(f"{path.name}.{n}").exists():
        n += 1
    return path.with_name(f"{path.name}.{n}")
