"""``gmodsctl show``: the parsed model as an indented tree or JSON."""

from __future__ import annotations

import click

from gmodsctl.check.lint import decode, parse_text
from gmodsctl.cli.common import UsageFailure
from gmodsctl.report.show import model_json, model_tree
from gmodsctl.report.text import render_diagnostic


@click.command()
@click.argument("path", type=click.Path())
@click.option("--format", "fmt", type=click.Choice(["text", "json", "gmods"]), default="text",
              show_default=True, help="Tree, JSON, or canonical .gmods text.")
def show(path: str, fmt: str) -> None:
    """Print the parsed model of PATH."""
    try:
        data = open(path, "rb").read()
    except OSError as err:
        raise UsageFailure(f"cannot open {path}: {err.strerror or err}") from None
    text, problem = decode(data)
    model = None
    if text is not None:
        model, problem = parse_text(text)
    if problem is not None or model is None:
        assert problem is not None
        click.echo(render_diagnostic(problem.at(path), text.splitlines() if text else None,
                                     False), err=True)
        raise SystemExit(1)
    if fmt == "json":
        click.echo(model_json(model))
    elif fmt == "gmods":
        from gmodsctl.model.printer import model_text

        click.echo(model_text(model), nl=False)
    else:
        click.echo(model_tree(model))
