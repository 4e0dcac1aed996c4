"""``gmodsctl render``: goal-model and instance-tree diagrams."""

from __future__ import annotations

from pathlib import Path

import click

from gmodsctl.cli.common import UsageFailure, role_model_option, role_paths
from gmodsctl.cli.run import load_model, read_trace
from gmodsctl.render.diagrams import (
    GraphvizMissing,
    dot_to,
    instances_dot,
    instances_mermaid,
    model_dot,
    model_mermaid,
)
from gmodsctl.trace import ops as T
from gmodsctl.trace.run import resolve_model_path, run_trace


@click.command()
@click.argument("model_path", metavar="[MODEL]", required=False, type=click.Path())
@click.option("--format", "fmt", type=click.Choice(["dot", "mermaid", "svg", "png"]),
              default="dot", show_default=True,
              help="dot and mermaid are text; svg is drawn by gmodsctl itself (no system "
                   "dependency); png needs Graphviz. svg and png need -o FILE.")
@click.option("--layout", type=click.Choice(["builtin", "graphviz"]), default="builtin",
              show_default=True, help="For svg: gmodsctl's own layout, or Graphviz's dot "
              "when it is installed.")
@click.option("-o", "--output", type=click.Path(), default=None, help="File (default stdout).")
@click.option("--roles", is_flag=True, help="The role model (Figs. 4.3, 5.8): added to the "
              "drawing in dot and mermaid; with svg, drawn on its own (goals, roles, "
              "capabilities, attributes, agents).")
@click.option("--trace", "trace_file", type=click.Path(), default=None,
              help="Draw the instance tree of this trace ...")
@click.option("--step", type=int, default=None, help="... after step N (default: the end).")
@role_model_option
def render(model_path: str | None, fmt: str, output: str | None, roles: bool,
           trace_file: str | None, step: int | None, layout: str = "builtin",
           role_model: tuple[str, ...] = ()) -> None:
    """Draw MODEL's goal model, or with --trace the instance tree at a step.

    Exit 0: drawn; 1: the model does not parse; 2: usage errors (no Graphviz for png or
    --layout graphviz, --step out of range).
    """
    builtin = fmt == "svg" and layout == "builtin"
    if builtin and output is None:
        raise UsageFailure("--format svg needs -o FILE")
    if step is not None and trace_file is None:
        raise UsageFailure("--step N needs --trace T (a goal model has no steps)")
    if trace_file is not None:
        trace = read_trace(trace_file)
        n_steps = sum(not isinstance(op, T.ModelRef | T.SemanticsOp) for op in trace.ops)
        if step is not None and not 0 <= step <= n_steps:
            raise UsageFailure(f"--step {step} is out of range: {trace_file} has {n_steps} "
                               f"steps (0-{n_steps})")
        mpath = Path(model_path) if model_path else resolve_model_path(trace)
        model = load_model(mpath, role_paths(role_model))
        report = run_trace(trace, model, until=step, keep_going=True)
        if builtin:
            from gmodsctl.render.svg import instances_svg
            if report.engine.root is None:
                raise UsageFailure("nothing is instantiated at that step")
            _write(output, instances_svg(report.engine, Path(trace_file).stem))
            return
        text = instances_mermaid(report.engine) if fmt == "mermaid" else \
            instances_dot(report.engine, Path(trace_file).stem)
    else:
        if model_path is None:
            raise UsageFailure("render needs a MODEL (or --trace)")
        model = load_model(Path(model_path), role_paths(role_model))
        if builtin:
            from gmodsctl.render.svg import model_svg, role_svg
            if roles and not model.roles:
                raise UsageFailure(f"{model_path} has no roles to draw")
            _write(output, role_svg(model) if roles else model_svg(model))
            return
        text = model_mermaid(model, roles) if fmt == "mermaid" else model_dot(model, roles)
    if fmt in ("svg", "png"):
        try:
            data = dot_to(fmt, text)
        except GraphvizMissing as err:
            raise UsageFailure(str(err)) from None
        if output is None:
            raise UsageFailure(f"--format {fmt} needs -o FILE")
        Path(output).write_bytes(data)
        click.echo(f"wrote {output}")
        return
    if output is None:
        click.echo(text, nl=False)
    else:
        Path(output).write_text(text, encoding="utf-8")
        click.echo(f"wrote {output}")


def _write(output: str | None, text: str) -> None:
    assert output is not None
    Path(output).write_text(text, encoding="utf-8")
    click.echo(f"wrote {output}")
