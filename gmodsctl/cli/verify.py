"""``gmodsctl verify``: prove Constraints 5.1-5.5 (and the CzM checks) or print a
replayable counterexample."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from gmodsctl.check.rules import RULES
from gmodsctl.cli.common import (
    POSITIVE_SECONDS,
    UsageFailure,
    check_writable,
    collect_models,
    role_paths,
    roles_option,
)
from gmodsctl.cli.run import load_model, read_trace, require_clean
from gmodsctl.report.diagnostics import Diagnostic
from gmodsctl.semantics.readings import ALL, Semantics, semantics
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import TraceError, resolve_model_path, run_trace


@click.command()
@click.argument("paths", nargs=-1, type=click.Path())
@click.option("--semantics", "sem_name", type=click.Choice(list(ALL)), default="corrected",
              show_default=True, help="The reading to verify.")
@click.option("--depth", type=int, default=6, show_default=True,
              help="Bounded model checking: operations per trace.")
@click.option("--instances", type=int, default=2, show_default=True,
              help="Bounded model checking: instances per spec goal.")
@click.option("--timeout", type=POSITIVE_SECONDS, default=10.0, show_default=True,
              help="Seconds per solver query (a timeout is unknown, never proved).")
@click.option("--bmc-budget", type=POSITIVE_SECONDS, default=60.0, show_default=True,
              help="Seconds: the outer safety limit of each bounded search.")
@click.option("--bmc-traces", type=click.IntRange(min=1), default=400_000, show_default=True,
              help="Traces the bounded search may examine: its budget, the same on any "
                   "machine (a depth starts only while the traces so far are under it).")
@click.option("--workers", type=click.IntRange(min=1), default=2, show_default=True,
              help="Processes for the bounded search (the same results with any number).")
@click.option("--bmc", "bmc_mode", type=click.Choice(["auto", "always", "never"]),
              default="auto", show_default=True,
              help="Bounded model checking: when the induction fails (auto), always, never.")
@click.option("--counterexample", "cx_file", type=click.Path(), default=None,
              help="Write the counterexample as a .trace that `gmodsctl run` replays.")
@click.option("--trace", "trace_file", type=click.Path(), default=None,
              help="Check C5.2-C5.5 after every step of a concrete trace instead.")
@click.option("--format", "fmt", type=click.Choice(["text", "json", "sarif", "github"]),
              default="text", show_default=True,
              help="sarif/github: what is not proved, as located results (properties at "
                   "their declarations).")
@click.option("--explain", is_flag=True, help="List every obligation and what it assumed.")
@click.option("--no-czm", is_flag=True, help="Skip the CzM goodness/PMF checks.")
@click.option("--property", "prop_names", multiple=True, metavar="NAME",
              help="Check only this property (repeatable); without it, verify checks the "
                   "constraints and every property.")
@click.option("--max-states", type=click.IntRange(min=1), default=200_000, show_default=True,
              help="Properties: distinct states the search may visit per property (the "
                   "budget that does not depend on machine load; --bmc-budget is the outer "
                   "time limit).")
@click.option("--html", "html_file", type=click.Path(), default=None,
              help="Write a `gmodsctl view` page (one model) that steps through the "
                   "counterexample and every property's counterexample or witness.")
@click.option("--witness-dir", type=click.Path(file_okay=False), default=None,
              help="Write every property's counterexample or witness as DIR/NAME.trace.")
@click.option("--certificate", "cert_file", type=click.Path(), default=None,
              help="Write the lemmas of every unbounded property proof as `lemma` "
                   "declarations (one model); pasted into the model, they prove the "
                   "properties again with --no-templates.")
@click.option("--no-templates", is_flag=True,
              help="Unbounded property proofs use the model's own lemmas only, not the "
                   "template lemmas gmodsctl searches (how a certificate is re-checked).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="A Dask scheduler (e.g. tcp://host:8786): each depth of the property "
                   "search is expanded on its workers and merged here in order, with the "
                   "results of one process.")
@roles_option
def verify(paths: tuple[str, ...], sem_name: str, depth: int, instances: int, timeout: float,
           bmc_budget: float, bmc_traces: int, workers: int, bmc_mode: str,
           cx_file: str | None,
           trace_file: str | None,
           fmt: str, explain: bool, no_czm: bool, prop_names: tuple[str, ...] = (),
           max_states: int = 200_000, witness_dir: str | None = None,
           html_file: str | None = None, cert_file: str | None = None,
           no_templates: bool = False, roles: tuple[str, ...] = (),
           scheduler: str | None = None) -> None:
    """Verify .gmods models (directories are searched for *.gmods).

    Exit 0: everything proved; 1: something violated; 2: usage error; 3: nothing violated
    but something unknown (a timeout or an invariant that is not inductive).
    """
    sem = semantics(sem_name)
    if trace_file is not None:
        raise SystemExit(_trace_mode(trace_file, sem_name if sem_name != "corrected" else None,
                                     roles))
    if depth < 1 or instances < 1:
        raise UsageFailure("--depth and --instances must be positive")
    if cx_file is not None:
        check_writable(cx_file, "--counterexample")
    files = collect_models(paths)
    if cx_file is not None and len(files) > 1:
        raise UsageFailure("--counterexample takes one model file")
    if html_file is not None:
        check_writable(html_file, "--html")
        if len(files) > 1:
            raise UsageFailure("--html takes one model file")
    if cert_file is not None:
        check_writable(cert_file, "--certificate")
        if len(files) > 1:
            raise UsageFailure("--certificate takes one model file")
    explorer = None
    if scheduler is not None:
        from verifier.distributed import ClusterExplorer, SchedulerUnavailable

        explorer = ClusterExplorer(scheduler)
        try:
            explorer.connect()          # before any work: a usage error, said at once
        except SchedulerUnavailable as err:
            raise UsageFailure(str(err)) from None
    try:
        _verify_files(paths, sem, depth, instances, timeout, bmc_budget, bmc_traces, workers,
                      bmc_mode, cx_file, fmt, explain, no_czm, prop_names, max_states,
                      witness_dir, html_file, cert_file, no_templates, roles, explorer)
    finally:
        if explorer is not None:
            explorer.close()


def _verify_files(paths: tuple[str, ...], sem: Semantics, depth: int, instances: int,
                  timeout: float, bmc_budget: float, bmc_traces: int, workers: int,
                  bmc_mode: str, cx_file: str | None, fmt: str, explain: bool,
                  no_czm: bool, prop_names: tuple[str, ...], max_states: int,
                  witness_dir: str | None, html_file: str | None, cert_file: str | None,
                  no_templates: bool, roles: tuple[str, ...], explorer: Any) -> None:
    """The files one by one (``verify`` after its usage checks); exits with the worst."""
    from gmodsctl.report.verify import render_json, render_text, report_json
    from verifier.run import Options, verify_model

    files = collect_models(paths)
    opts = Options(depth, instances, timeout, bmc_budget, bmc_mode, not no_czm,
                   prop_names or None, max_states, bmc_traces, workers,
                   templates=not no_templates, explorer=explorer)
    if witness_dir is not None:
        check_writable(str(Path(witness_dir) / "x.trace"), "--witness-dir")
    if prop_names and len(files) > 1:
        raise UsageFailure("--property takes one model file")
    docs = []
    diags: list[Diagnostic] = []
    names: list[str] = []
    worst = 0
    for f in files:
        model = load_model(f, role_paths(roles))
        try:
            require_clean(model, f)
        except SystemExit:
            worst = 1
            continue
        _check_names(model, prop_names)
        rep = verify_model(model, str(f), sem, opts)
        if cert_file is not None:
            _write_certificate(rep, cert_file)
        prop_traces = _write_property_traces(rep, Path(f), sem.name, cx_file, witness_dir,
                                             fmt == "text", len(files) > 1)
        cx = rep.bmc.counterexample if rep.bmc else None
        cx_text = replay = None
        if cx is not None:
            target = Path(cx_file) if cx_file else Path(f).parent / "counterexample.trace"
            from verifier.bmc import relative_model_path

            cx_text = cx.trace_text(relative_model_path(Path(f), target), depth)
            replay = _replay(cx_text, str(target), model)
            if cx_file is not None:
                Path(cx_file).parent.mkdir(parents=True, exist_ok=True)
                Path(cx_file).write_text(cx_text, encoding="utf-8")
        if fmt == "json":
            docs.append(report_json(rep, cx_text, replay, prop_traces))
        elif fmt in ("sarif", "github"):
            from gmodsctl.report.verify import verify_diagnostics

            diags.extend(verify_diagnostics(rep, prop_traces))
            names.append(str(f))
        else:
            click.echo(render_text(rep, replay, explain))
            for _, where in prop_traces.values():
                if where is not None:
                    click.echo(f"  trace written to {where} (replay: gmodsctl run {where})")
            if cx is not None and cx_file is not None:
                click.echo(f"  counterexample written to {cx_file} "
                           f"(replay: gmodsctl run {cx_file})")
        if html_file is not None:
            _write_page(html_file, model, rep, str(f), cx_text, replay, prop_traces,
                        fmt == "text")
        code = 1 if rep.violated else 3 if rep.unknown else 0
        worst = max(worst, code, key=lambda c: {0: 0, 3: 1, 1: 2}[c])
    if fmt == "json":
        click.echo(render_json(docs))
    elif fmt == "sarif":
        from gmodsctl.report.formats import render_sarif

        click.echo(render_sarif(names, diags, RULES))
    elif fmt == "github":
        from gmodsctl.report.formats import render_github

        text = render_github(diags)
        if text:
            click.echo(text)
    raise SystemExit(worst)


def _write_page(html_file: str, model: object, rep: object, where: str, cx_text: str | None,
                replay: str | None, prop_traces: dict[str, tuple[str | None, str | None]],
                loud: bool) -> None:
    """The counterexample and the properties' traces on one `view` page."""
    from gmodsctl.cli.at3 import write_atomically
    from gmodsctl.render.page import page_html, trace_view

    views = []
    if cx_text is not None:
        trace = parse_trace(cx_text, html_file)
        views.append(trace_view("counterexample", trace, model,  # type: ignore[arg-type]
                                semantics(trace.semantics or "corrected"),
                                note=replay or "", max_steps=10**6))
    verdicts = {r.prop.name: r.verdict.value for r in rep.props}  # type: ignore[attr-defined]
    for name, (text, _) in prop_traces.items():
        if text is None:
            continue
        trace = parse_trace(text, html_file)
        views.append(trace_view(name, trace, model,  # type: ignore[arg-type]
                                semantics(trace.semantics or "corrected"),
                                note=f"property {name}: {verdicts.get(name, '')}",
                                max_steps=10**6))
    sub = f"{where} - " + ("nothing to step through: no counterexample or witness"
                           if not views else f"{len(views)} trace(s) from gmodsctl verify")
    write_atomically(Path(html_file), page_html(model, views, subtitle=sub))  # type: ignore[arg-type]
    if loud:
        click.echo(f"  page written to {html_file} (open it in a browser)")


def _write_certificate(rep: Any, cert_file: str) -> None:
    """Every window proof's lemmas, as declarations to paste into the model."""
    from gmodsctl.cli.at3 import write_atomically
    from gmodsctl.report.verify import certificate_lines

    lines = [f"// certificate of the unbounded property proofs of {rep.path}, written by "
             "gmodsctl verify --certificate: each lemma is checked again like a property, "
             "and `verify --no-templates` proves the properties from these alone"]
    for r in rep.props:
        if r.certificate:
            lines.append(f"// property {r.prop.name}")
            lines += certificate_lines(r)
    write_atomically(Path(cert_file), "\n".join(lines) + "\n")


def _check_names(model: object, names: tuple[str, ...]) -> None:
    from gmodsctl.model.suggest import did_you_mean

    known = [p.name for p in model.properties]  # type: ignore[attr-defined]
    for n in names:
        if n not in known:
            raise UsageFailure(f"no property {n}{did_you_mean(n, known)} (the model's "
                               f"properties: {', '.join(known) or 'none'})")


def _write_property_traces(rep: object, model_path: Path, sem: str, cx_file: str | None,
                           witness_dir: str | None, quiet: bool, many: bool = False
                           ) -> dict[str, tuple[str | None, str | None]]:
    """Each property's trace text, and where it was written: ``--counterexample FILE``
    takes the one trace when one property was selected; ``--witness-dir`` takes all."""
    from gmodsctl.cli.at3 import write_atomically
    from verifier.bmc import relative_model_path

    out: dict[str, tuple[str | None, str | None]] = {}
    results = rep.props  # type: ignore[attr-defined]
    only = len(results) == 1 and not rep.constraints  # type: ignore[attr-defined]
    for r in results:
        if r.ops is None:
            out[r.prop.name] = (None, None)
            continue
        target: Path | None = None
        if witness_dir is not None:
            # several models may share property names: DIR/MODEL.NAME.trace then
            name = f"{model_path.stem}.{r.prop.name}" if many else r.prop.name
            target = Path(witness_dir) / f"{name}.trace"
        elif cx_file is not None and only:
            target = Path(cx_file)
        where = target or model_path.parent / f"{r.prop.name}.trace"
        text = r.trace_text(relative_model_path(model_path, where), sem)
        if target is not None:
            target.parent.mkdir(parents=True, exist_ok=True)
            write_atomically(target, text)
        out[r.prop.name] = (text, str(target) if target is not None else None)
    return out


def _replay(cx_text: str, where: str, model: object) -> str | None:
    """Run the counterexample on the interpreter: the violation it shows."""
    trace = parse_trace(cx_text, where)
    report = run_trace(trace, model, semantics(trace.semantics or "corrected"))  # type: ignore[arg-type]
    found = report.first_violation
    if found is None:
        failed = report.failures[0].error if report.failures else "no failure"
        return f"(the interpreter did not reproduce it: {failed})"
    step, v = found
    return f"step {step.step}: {v}"


def _trace_mode(trace_file: str, sem_name: str | None, roles: tuple[str, ...] = ()) -> int:
    trace = read_trace(trace_file)
    try:
        mpath = resolve_model_path(trace)
    except TraceError as err:
        raise UsageFailure(str(err)) from None
    model = load_model(mpath, role_paths(roles))
    sem = semantics(sem_name or trace.semantics or "corrected")
    report = run_trace(trace, model, sem, check_constraints=True, keep_going=True)
    found = report.first_violation
    steps = len(report.steps)
    if found is None:
        refused = [s for s in report.steps if s.error and s.error.startswith("refused")]
        click.echo(f"{trace_file}: C5.2-C5.5 hold after all {steps} steps "
                   f"(semantics {sem.name})" +
                   (f"; {len(refused)} operations were refused" if refused else ""))
        return 0
    step, v = found
    click.echo(f"{trace_file}:{step.line}: step {step.step} ({step.op}): {v}")
    return 1
