"""``gmodsctl run``: run a trace on the interpreter."""

from __future__ import annotations

import json
from pathlib import Path

import click

from gmodsctl.check.lint import decode, parse_text
from gmodsctl.check.rules import diag
from gmodsctl.cli.common import (
    MAX_TRACE_BYTES,
    UsageFailure,
    check_model_file,
    read_input,
    role_paths,
    roles_option,
)
from gmodsctl.model import Model
from gmodsctl.parse import ParseFailure
from gmodsctl.report.diagnostics import Severity
from gmodsctl.report.runlog import render_jsonl, render_log, state_json, state_tree
from gmodsctl.report.text import render_diagnostic
from gmodsctl.semantics.readings import ALL, semantics
from gmodsctl.trace.ops import Trace
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import TraceError, for_long_runs, resolve_model_path, run_trace


def read_trace(path: str) -> Trace:
    if Path(path).suffix in (".gmods", ".goal", ".role"):
        raise UsageFailure(f"{path} is a model file, not a trace: `gmodsctl check {path}` or "
                           f"`gmodsctl sim {path}` use it")
    data = read_input(path, MAX_TRACE_BYTES)
    text, problem = decode(data)
    if problem is not None or text is None:
        assert problem is not None
        click.echo(render_diagnostic(problem.at(path), None, False), err=True)
        raise SystemExit(1)
    try:
        return parse_trace(text, path)
    except ParseFailure as f:
        d = diag("syntax", f.message, f.span, "see docs/traces.md").at(path)
        click.echo(render_diagnostic(d, text.splitlines(), False), err=True)
        raise SystemExit(1) from None


def load_model(path: Path, roles: list[Path] | None = None) -> Model:
    """A model file (``.gmods``, or an agentTool III ``.goal`` with its ``.role`` files),
    or its one diagnostic on stderr and exit 1."""
    if path.suffix == ".trace":
        raise UsageFailure(f"{path} is a trace file, not a model: `gmodsctl run {path}` runs "
                           "it (and names its model)")
    check_model_file(path)
    data = read_input(path)
    if path.suffix == ".goal":
        return _load_at3(path, data, roles)
    text, problem = decode(data)
    model = None
    if text is not None:
        model, problem = parse_text(text)
    if problem is not None or model is None:
        assert problem is not None
        click.echo(render_diagnostic(problem.at(str(path)), text.splitlines() if text else None,
                                     False), err=True)
        raise SystemExit(1)
    assert text is not None
    _LOADED[str(path)] = (data, text, model)
    return model


_LOADED: dict[str, tuple[bytes, str, Model]] = {}
"""What :func:`load_model` read per path (bytes, decoded text, model): ``require_clean``
looks the file up in ``check``'s result cache, or checks the model it was given."""


def _load_at3(path: Path, data: bytes, roles: list[Path] | None) -> Model:
    from gmodsctl.at3 import At3Failure, load_at3  # startup: XML readers only for .goal

    try:
        return load_at3(path, roles)
    except OSError as err:
        raise UsageFailure(f"cannot open {err.filename or path}: {err.strerror or err}") \
            from None
    except At3Failure as err:
        lines = data.decode("utf-8", errors="replace").splitlines()
        for d in err.diagnostics:
            click.echo(render_diagnostic(d, lines if d.file == str(path) else None, False),
                       err=True)
        raise SystemExit(1) from None


def require_clean(model: Model, path: Path) -> None:
    """A model with ``check`` errors is not run, simulated or verified: its errors go to
    stderr and the command exits 1 (the interpreter and the verifier assume a model that
    passes ``check``; docs/cli.md)."""
    from gmodsctl.check import cache
    from gmodsctl.check.results import selection_for

    selection = selection_for(path.resolve().parent)
    loaded = _LOADED.get(str(path))
    if loaded is not None and loaded[2] is model and path.suffix == ".gmods":
        # the model as `check` sees this file: its result cache (the same key, sealed
        # entries), else the very lint `check` runs, on the model already parsed, kept
        data, text, _ = loaded
        result = cache.lookup(data, path, selection)
        if result is None:
            from gmodsctl.check.lint import lint_text

            result = lint_text(text, str(path), selection.config(), parse=lambda _: model)
            cache.store(data, path, selection, result)
        kept = result.diagnostics
    else:
        from gmodsctl.check.checkers import check_model
        from gmodsctl.check.lint import LintResult, apply_config

        try:
            text = path.read_text(encoding="utf-8", errors="replace")
        except OSError:
            text = ""
        found = [d if d.file else d.at(str(path)) for d in check_model(model)]
        kept = apply_config(LintResult(str(path), found, model, text),
                            selection.config()).diagnostics
    errors = [d for d in kept if d.severity is Severity.ERROR]
    if not errors:
        return
    lines = text.splitlines() or None
    for d in errors:
        click.echo(render_diagnostic(d if d.file else d.at(str(path)), lines, False), err=True)
    click.echo(f"gmodsctl: {path} has {len(errors)} error(s) (see `gmodsctl check`); nothing "
               "was run or proved", err=True)
    raise SystemExit(1)


@click.command()
@click.argument("trace_file", metavar="TRACE", type=click.Path())
@click.option("--model", "model_path", type=click.Path(), default=None,
              help="Use this model instead of the trace's `model` line.")
@click.option("--semantics", "sem_name", type=click.Choice(list(ALL)), default=None,
              help="Reading of the semantics (default: the trace's, else corrected).")
@click.option("--keep-going", is_flag=True, help="Go on after a refused operation or failed "
              "expect.")
@click.option("--until", type=click.IntRange(min=1), default=None, metavar="N",
              help="Stop after step N (1 or more).")
@click.option("--log", "log_fmt", type=click.Choice(["text", "jsonl", "none"]), default="text",
              show_default=True, help="The step log on stdout.")
@click.option("--state", "show_state", is_flag=True, help="Print the final instance tree.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True, help="Format of --state.")
@click.option("--check-constraints/--no-check-constraints", default=True, show_default=True,
              help="Check Constraints 5.2-5.5 after every step.")
@click.option("--lenient", is_flag=True, help="Ignore keys a goal lacks (Fig. 5.24) instead of "
              "refusing (Def. 5.8).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed for allocation.")
@roles_option
def run(trace_file: str, model_path: str | None, sem_name: str | None, keep_going: bool,
        until: int | None, log_fmt: str, show_state: bool, fmt: str, check_constraints: bool,
        lenient: bool, seed: int,
        roles: tuple[str, ...] = ()) -> None:
    """Run TRACE on the instance-model interpreter.

    Exit 0 when every operation succeeded and every expect held, 1 otherwise, 2 on usage
    errors.
    """
    if fmt == "json" and not show_state:
        raise UsageFailure("--format json formats the final state: add --state (the step "
                           "log's machine format is --log jsonl)")
    trace = read_trace(trace_file)
    try:
        mpath = resolve_model_path(trace, model_path)
        sem = semantics(sem_name or trace.semantics or "corrected")
    except (TraceError, ValueError) as err:
        raise UsageFailure(str(err)) from None
    model = load_model(mpath, role_paths(roles))
    require_clean(model, mpath)
    for_long_runs()
    report = run_trace(trace, model, sem, keep_going=keep_going, until=until,
                       check_constraints=check_constraints, lenient=lenient, seed=seed)
    if log_fmt == "text":
        click.echo(render_log(report))
    elif log_fmt == "jsonl":
        out = render_jsonl(report, sem.name)
        if out:
            click.echo(out)
    if show_state:
        if fmt == "json":
            click.echo(json.dumps(state_json(report.engine), indent=2, ensure_ascii=False))
        else:
            click.echo(state_tree(report.engine))
    failures = report.failures
    if log_fmt == "text":
        if failures:
            f = failures[0]
            click.echo(f"{trace_file}:{f.line}: step {f.step} failed: {f.error}")
        ok = len(report.steps) - len(failures)
        click.echo(f"{len(report.steps)} steps: {ok} passed, {len(failures)} failed "
                   f"(semantics {sem.name})")
    elif failures:
        # no silent failure: whatever --log says, the first failure reaches stderr
        f = failures[0]
        click.echo(f"{trace_file}:{f.line}: step {f.step} failed: {f.error}", err=True)
    raise SystemExit(1 if failures else 0)
