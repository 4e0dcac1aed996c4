"""``gmodsctl view``: one self-contained HTML page of a model and its traces."""

from __future__ import annotations

from pathlib import Path

import click

from gmodsctl.cli.common import UsageFailure, check_writable, role_model_option, role_paths
from gmodsctl.cli.run import load_model, read_trace
from gmodsctl.render.page import MAX_STEPS, TooManySteps, TraceView, page_html, trace_view
from gmodsctl.semantics.readings import ALL, semantics
from gmodsctl.trace.run import TraceError, resolve_model_path


@click.command()
@click.argument("model_path", metavar="[MODEL]", required=False, type=click.Path())
@click.option("--trace", "trace_files", multiple=True, type=click.Path(),
              help="A trace to step through (repeat for several); its `model` line names "
                   "MODEL when MODEL is not given.")
@click.option("-o", "--output", type=click.Path(), default=None,
              help="The page (default: MODEL's or the first trace's name with .html).")
@click.option("--semantics", "sem_name", type=click.Choice(list(ALL)), default=None,
              help="Reading of the semantics (default: each trace's, else corrected).")
@click.option("--max-steps", type=click.IntRange(min=1), default=MAX_STEPS, show_default=True,
              help="Refuse traces longer than this (the page holds a drawing per step).")
@role_model_option
def view(model_path: str | None, trace_files: tuple[str, ...], output: str | None,
         sem_name: str | None, max_steps: int, role_model: tuple[str, ...] = ()) -> None:
    """Write one self-contained HTML page: the goal model, the role model and, with
    --trace, a step slider over each trace's instance tree.

    Exit 0: written; 1: the model does not parse; 2: usage errors.
    """
    traces = [read_trace(t) for t in trace_files]
    if model_path is None and not traces:
        raise UsageFailure("view needs a MODEL (or --trace)")
    try:
        mpath = Path(model_path) if model_path else resolve_model_path(traces[0])
    except TraceError as err:
        raise UsageFailure(str(err)) from None
    target = Path(output) if output else \
        (mpath if model_path else Path(trace_files[0])).with_suffix(".html")
    check_writable(str(target), "-o")
    model = load_model(mpath, role_paths(role_model))
    views: list[TraceView] = []
    for path, trace in zip(trace_files, traces, strict=True):
        try:
            sem = semantics(sem_name or trace.semantics or "corrected")
            views.append(trace_view(Path(path).name, trace, model, sem, max_steps))
        except (TooManySteps, ValueError) as err:
            raise UsageFailure(str(err)) from None
    from gmodsctl.cli.at3 import write_atomically

    write_atomically(target, page_html(model, views, subtitle=str(mpath)))
    click.echo(f"wrote {target}")
