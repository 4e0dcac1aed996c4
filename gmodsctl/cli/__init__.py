"""The command line. Thin: each command parses options, calls library functions and
renders their results. One click module per subcommand."""

from __future__ import annotations

import sys
from typing import Any

from gmodsctl import _regex

_regex.seed()   # before click and the standard library modules it imports compile theirs

import click  # noqa: E402

from gmodsctl import __version__  # noqa: E402
from gmodsctl.check.config_error import ConfigError  # noqa: E402
from gmodsctl.cli.common import UsageFailure  # noqa: E402

COMMANDS: dict[str, tuple[str, str, str]] = {
    "check": ("gmodsctl.cli.check", "check",
              "Lint .gmods and agentTool III .goal files (directories are searched for both)."),
    "show": ("gmodsctl.cli.show", "show", "Print the parsed model of PATH."),
    "import": ("gmodsctl.cli.at3", "import_",
               "Translate an agentTool III goal model (and role models) into a .gmods model."),
    "export": ("gmodsctl.cli.at3", "export",
               "Write a model as agentTool III .goal and .role files (the GMoDS 2.1 runtime "
               "reads them)."),
    "run": ("gmodsctl.cli.run", "run", "Run TRACE on the instance-model interpreter."),
    "verify": ("gmodsctl.cli.verify", "verify",
               "Verify .gmods models (directories are searched for *.gmods)."),
    "allocate": ("gmodsctl.cli.allocate", "allocate",
                 "Assign the unassigned active leaf goals of MODEL to agents."),
    "sim": ("gmodsctl.cli.sim", "sim",
            "Simulate MODEL interactively: the trace operations plus show, agents, "
            "assignments, events, check, verify, undo, redo, save, load, history and help."),
    "render": ("gmodsctl.cli.render", "render",
               "Draw MODEL's goal model, or with --trace the instance tree at a step."),
    "view": ("gmodsctl.cli.view", "view",
             "Write one self-contained HTML page: the goal model, the role model and, with "
             "--trace, a step slider over each trace's instance tree."),
    "experiment": ("gmodsctl.cli.experiment", "experiment",
                   "Reproduce the thesis's evaluations (docs/experiments.md)."),
    "fmt": ("gmodsctl.cli.fmt", "fmt",
            "Lay out .gmods and .trace files canonically, keeping every comment and the "
            "order."),
    "lsp": ("gmodsctl.cli.lsp", "lsp",
            "Run the language server on stdio (editors start it; docs/editors.md)."),
    "completion": ("gmodsctl.cli.completion", "completion",
                   "Print the completion script for SHELL (bash, zsh or fish)."),
}
"""name -> (module, attribute, one-line help). Commands are imported when they run, so
`gmodsctl --version` or `check` never loads z3, numpy or matplotlib (a test binds the
help lines to the commands' own docstrings)."""


class _Group(click.Group):
    """Turns any unexpected exception into one line and exit 2 (``--debug`` shows it);
    imports a command only when it is used."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*COMMANDS, *self.commands})

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name in self.commands:
            return self.commands[name]
        if name not in COMMANDS:
            return None
        module, attr, _ = COMMANDS[name]
        import importlib

        cmd: click.Command = getattr(importlib.import_module(module), attr)
        self.commands[name] = cmd
        resume_collection()
        return cmd

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(n, COMMANDS[n][2] if n in COMMANDS else
                 self.commands[n].get_short_help_str(limit=formatter.width))
                for n in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException):
            raise
        except UsageFailure as err:
            click.echo(f"gmodsctl: {err}", err=True)
            ctx.exit(2)
        except ConfigError as err:   # [tool.gmodsctl]: a usage error, as on the command line
            click.echo(f"gmodsctl: {err}", err=True)
            ctx.exit(2)
        except KeyboardInterrupt:
            click.echo("gmodsctl: interrupted", err=True)
            ctx.exit(130)
        except BrokenPipeError:
            raise  # the reader left (`| head`): not a bug; main() ends quietly
        except OSError as err:   # the output could not be written (a full disk, /dev/full)
            click.echo(f"gmodsctl: {_io_failure(err)}", err=True)
            if err.filename is None:
                _discard_stdout()    # what is still buffered would fail again at exit
            ctx.exit(2)
        except Exception as err:  # noqa: BLE001 - the last line of defence
            if ctx.obj and ctx.obj.get("debug"):
                import traceback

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


COLLECTION_PAUSED = False
"""Set by the console entry point (:mod:`gmodsctl._start`), which starts with the garbage
collector off: it is turned on again once the command to run is imported."""


def resume_collection() -> None:
    """After a start with the collector off: freeze what the start made (modules, classes,
    the commands: kept out of later collections, as none of it would be freed) and turn
    collection on for the command's own work."""
    global COLLECTION_PAUSED
    if COLLECTION_PAUSED:
        COLLECTION_PAUSED = False
        import gc

        gc.freeze()
        gc.enable()


HARD_EXIT = frozenset({"check", "run"})
"""Commands whose process ends without tearing the interpreter down (:func:`main`)."""


def main(argv: list[str] | None = None) -> None:
    """The console entry point. After ``check`` and ``run`` the process ends with
    ``os._exit`` once its output is flushed, as mypy's does: tearing the interpreter down
    frees every object one by one (the model, the modules) and runs a last full
    collection, 0.2-0.4 s after checking a 10,000-goal model, and neither command leaves
    anything for exit handlers to do (it has written its output and its cache entry by
    then). Other commands (servers, workers, the simulator) exit normally; so does
    everything called in-process (``cli`` itself, as tests and library users call it)."""
    args = argv if argv is not None else sys.argv[1:]
    try:
        cli.main(args=args, prog_name="gmodsctl")
    except SystemExit as done:
        command = next((a for a in args if a != "--debug"), None)
        if command in HARD_EXIT:
            _hard_exit(done.code)
        raise
    except BrokenPipeError:
        _broken_pipe()


def _hard_exit(code: object) -> None:
    import os

    if code is not None and not isinstance(code, int):
        if sys.stderr is not None:
            print(code, file=sys.stderr)  # what SystemExit does with a message
        code = 1
    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:       # None: closed when the process started (`>&-`)
                stream.flush()
    except BrokenPipeError:
        _broken_pipe()
    except OSError as err:
        os.write(2, f"gmodsctl: {_io_failure(err)}\n".encode())
        os._exit(2)
    os._exit(code or 0)


def _discard_stdout() -> None:
    import io
    import os

    if sys.stdout is None:
        return
    try:
        fd = sys.stdout.fileno()
    except (OSError, ValueError, io.UnsupportedOperation):   # not a file (in-process)
        return
    os.dup2(os.open(os.devnull, os.O_WRONLY), fd)


def _io_failure(err: OSError) -> str:
    """An OSError that reached the top: the environment's failure, not a bug of ours."""
    where = f"{err.filename}: " if err.filename else "cannot write the output: "
    return f"{where}{err.strerror or err}"


def _broken_pipe() -> None:
    import os

    # the reader of our output went away: stop writing, exit as `head` expects
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    sys.exit(141)
