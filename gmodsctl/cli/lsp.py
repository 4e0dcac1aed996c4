"""``gmodsctl lsp``: the language server, for editors to start (docs/editors.md)."""

from __future__ import annotations

import click


@click.command()
@click.option("--stdio", is_flag=True, help="Talk over stdin/stdout (the default and only "
              "transport; accepted because editor clients pass it).")
def lsp(stdio: bool) -> None:
    """Run the language server on stdio (editors start it; docs/editors.md).

    Exit 0 when the editor shuts it down; 2 on usage errors.
    """
    from gmodsctl.lsp.server import serve

    serve()
