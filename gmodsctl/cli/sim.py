"""``gmodsctl sim``: the interactive simulator (a script when stdin is not a terminal)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import click

from gmodsctl.cli.common import UsageFailure, role_paths, roles_option
from gmodsctl.cli.run import load_model, read_trace, require_clean
from gmodsctl.model import Model
from gmodsctl.semantics.readings import ALL, Semantics, semantics
from gmodsctl.sim import journal as J
from gmodsctl.sim.session import Session
from gmodsctl.trace.ops import Trace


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
@click.option("--resume", is_flag=True, help="Replay the journal of an earlier session "
              "(stops at the first line that is not a clean operation, changing nothing).")
@click.option("--upto", type=click.IntRange(min=0), default=None, metavar="N",
              help="With --resume: replay only the journal's first N lines (the clean "
                   "prefix a failed resume names); the original is copied aside first.")
@click.option("--history", "history_file", type=click.Path(), default=None,
              help="History file of the prompt (default ~/.gmodsctl_history).")
@roles_option
def sim(model_path: str, trace_file: str | None, start_values: str | None,
        sem_name: str | None, journal: str | None, resume: bool, upto: int | None,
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
    try:
        session, lock = _open_journal(model, model_path, sem, jpath, resume, upto)
    except J.ReplayError as err:
        click.echo(f"gmodsctl: {err}", err=True)
        raise SystemExit(1) from None
    except J.JournalError as err:
        raise UsageFailure(str(err)) from None
    try:
        _run(session, trace, start_values, history_file)
    finally:
        lock.release()


def _open_journal(model: Model, model_path: str, sem: Semantics, jpath: Path, resume: bool,
                  upto: int | None) -> tuple[Session, J.Lock]:
    """The session, its journal replayed (``--resume``) or begun, and its lock."""
    J.check_path(jpath)
    if upto is not None and not resume:
        raise J.JournalError("--upto goes with --resume")
    if resume:
        if not jpath.exists():
            raise J.JournalError(f"no journal to resume at {jpath}")
        lock = J.Lock(jpath)
        holder = lock.acquire()
        if holder is not None:
            who = f" (pid {holder})" if holder else ""
            raise J.JournalError(f"journal {jpath} is in use by another session{who}; "
                                 "resume it when that session has ended")
    else:
        jpath, lock, note = J.claim(jpath)
        if note:
            click.echo(note, err=True)
    try:
        session = _begin(model, model_path, sem, jpath, resume, upto)
    except BaseException:
        lock.release()
        raise
    return session, lock


def _begin(model: Model, model_path: str, sem: Semantics, jpath: Path, resume: bool,
           upto: int | None) -> Session:
    session = Session(model, model_path, sem, None)  # no journaling while replaying it
    if resume:
        got = J.read(jpath)
        lines = got.lines if upto is None else got.lines[:upto]
        done, problem = J.replay(session, lines)
        if problem is None and upto is None and got.problem is not None:
            problem = got.problem
        if problem is not None:
            line, why = problem
            raise J.ReplayError(
                f"{jpath}:{line}: {why}\n  lines 1-{done} replay cleanly; nothing was run "
                f"or changed. To continue from them: gmodsctl sim {model_path} --journal "
                f"{jpath} --resume --upto {done} (the journal is copied aside first)")
        if upto is not None and upto < len(got.lines) + (got.problem is not None):
            backup = J.aside(jpath)
            shutil.copy2(jpath, backup)
            click.echo(f"kept the original journal as {backup}", err=True)
        session.journal = jpath
        session._rewrite_journal()  # atomic: a kill now leaves the old or the new journal
        click.echo(f"resumed {len(session.ops)} operations from {jpath}")
        return session
    if jpath.exists() and jpath.read_bytes().strip():
        # never truncate an earlier session's journal: it may be the only copy of its work
        aside = J.aside(jpath)
        jpath.replace(aside)
        n = sum(1 for line in aside.read_bytes().splitlines() if line.strip())
        click.echo(f"an earlier journal at {jpath} holds {n} operations: moved it to {aside} "
                   f"(resume it with: gmodsctl sim {model_path} --journal {aside} --resume)",
                   err=True)
    session.journal = jpath
    jpath.write_text("", encoding="utf-8")
    return session


def _run(session: Session, trace: Trace | None, start_values: str | None,
         history_file: str | None) -> None:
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

