"""``gmodsctl completion SHELL``: the shell completion script (click's), to source from
the shell's start-up file (docs/cli.md)."""

from __future__ import annotations

import click

SHELLS = ("bash", "zsh", "fish")


@click.command()
@click.argument("shell", type=click.Choice(SHELLS))
def completion(shell: str) -> None:
    """Print the completion script for SHELL (bash, zsh or fish).

    Exit 0: printed; 2: an unknown shell.
    """
    from click.shell_completion import get_completion_class

    from gmodsctl.cli import cli

    cls = get_completion_class(shell)
    assert cls is not None
    comp = cls(cli, {}, "gmodsctl", "_GMODSCTL_COMPLETE")
    click.echo(comp.source())
