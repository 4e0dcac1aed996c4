"""``gmodsctl show``: the parsed model as an indented tree or JSON."""

from __future__ import annotations

from pathlib import Path

import click

from gmodsctl.cli.common import role_paths, roles_option
from gmodsctl.cli.run import load_model
from gmodsctl.report.show import model_json, model_tree


@click.command()
@click.argument("path", type=click.Path())
@click.option("--format", "fmt", type=click.Choice(["text", "json", "gmods"]), default="text",
              show_default=True, help="Tree, JSON, or canonical .gmods text.")
@roles_option
def show(path: str, fmt: str, roles: tuple[str, ...] = ()) -> None:
    """Print the parsed model of PATH.

    Exit 0: printed; 1: the file does not parse; 2: usage errors.
    """
    model = load_model(Path(path), role_paths(roles))
    if fmt == "json":
        click.echo(model_json(model))
    elif fmt == "gmods":
        from gmodsctl.model.printer import model_text

        click.echo(model_text(model), nl=False)
    else:
        click.echo(model_tree(model))
