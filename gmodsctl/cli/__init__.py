"""The command line. Thin: each command parses options, calls library functions and
renders their results. One click module per subcommand."""

from __future__ import annotations

import sys
import traceback
from typing import Any

import click

from gmodsctl import __version__
from gmodsctl.cli.common import UsageFailure


class _Group(click.Group):
    """Turns any unexpected exception into one line and exit 2 (``--debug`` shows it)."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException):
            raise
        except UsageFailure as err:
            click.echo(f"gmodsctl: {err}", err=True)
            ctx.exit(2)
        except KeyboardInterrupt:
            click.echo("gmodsctl: interrupted", err=True)
            ctx.exit(130)
        except Exception as err:  # noqa: BLE001 - the last line of defence
            if ctx.obj and ctx.obj.get("debug"):
                traceback.print_exc()
            else:
                click.echo(f"gmodsctl: internal error ({type(err).__name__}: {err}); this is a "
                           "bug - please report it, rerun with --debug for the traceback",
                           err=True)
            ctx.exit(2)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="gmodsctl")
@click.option("--debug", is_flag=True, help="Show Python tracebacks of internal errors.")
@click.pass_context
def cli(ctx: click.Context, debug: bool) -> None:
    """Goal models of adaptive multiagent organizations: check, verify, run, allocate."""
    ctx.ensure_object(dict)
    ctx.obj["debug"] = debug


def _register() -> None:
    from gmodsctl.cli import at3, check, show

    cli.add_command(check.check)
    cli.add_command(show.show)
    cli.add_command(at3.import_)
    cli.add_command(at3.export)
    for mod in ("run", "verify", "allocate", "sim", "render", "experiment"):
        try:
            module = __import__(f"gmodsctl.cli.{mod}", fromlist=[mod])
        except ImportError:
            continue
        cli.add_command(getattr(module, mod))


_register()


def main(argv: list[str] | None = None) -> None:
    cli.main(args=argv if argv is not None else sys.argv[1:], prog_name="gmodsctl")
