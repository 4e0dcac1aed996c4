"""``gmodsctl fmt``: lay out models and traces canonically, keeping comments and order."""

from __future__ import annotations

import difflib
from pathlib import Path

import click

from gmodsctl.cli.common import MAX_MODEL_BYTES, MAX_TRACE_BYTES, UsageFailure, read_input


def _files(paths: tuple[str, ...]) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out += sorted(x for x in p.rglob("*") if x.suffix in (".gmods", ".trace")
                          and x.is_file())    # not a FIFO or a device named like a model
        elif p.is_file():
            out.append(p)
        else:
            raise UsageFailure(f"no such file or directory: {p}")
    return out


def _read(text: str, f: Path) -> tuple[object, str | None]:
    """What the file says (the parsed model, spans excluded from equality, or the
    trace's operations), or where it does not parse."""
    from gmodsctl.parse.errors import ParseFailure

    try:
        return _meaning(text, f), None
    except ParseFailure as err:
        return None, f"line {err.span.line}, column {err.span.col}: {err}"


def _meaning(text: str, f: Path) -> object:
    """What the file says: the parsed model (spans excluded from equality) or trace."""
    if f.suffix == ".trace":
        from gmodsctl.trace.parse import parse_trace

        return parse_trace(text, str(f)).ops   # line and text are not compared
    from gmodsctl.parse import parse_model

    return parse_model(text)


@click.command()
@click.argument("paths", nargs=-1, required=True, type=click.Path())
@click.option("--check", "check_only", is_flag=True,
              help="Change nothing; exit 1 when a file would change.")
@click.option("--diff", "show_diff", is_flag=True, help="Print what would change.")
def fmt(paths: tuple[str, ...], check_only: bool, show_diff: bool) -> None:
    """Lay out .gmods and .trace files canonically, keeping every comment and the order.

    Exit 0: formatted (or nothing to do); 1: with --check, a file would change; 2: a file
    was skipped (not UTF-8, or it does not parse) or a usage error.
    """
    from gmodsctl.cli.at3 import write_atomically
    from gmodsctl.format import format_text

    changed = []
    skipped = 0
    for f in _files(paths):
        try:
            # bytes, not read_text: universal newlines would turn a lone CR (which ends
            # no `//` comment for the parser) into a line break (issue 28)
            data = read_input(f, MAX_TRACE_BYTES if f.suffix == ".trace" else MAX_MODEL_BYTES)
            bom = data.startswith(b"\xef\xbb\xbf")
            text = data.decode("utf-8").removeprefix("\ufeff")
        except (OSError, UnicodeDecodeError) as err:
            click.echo(f"gmodsctl: skipped {f}: {getattr(err, 'reason', err)} (not UTF-8 "
                       "text)", err=True)
            skipped += 1
            continue
        meaning, problem = _read(text, f)     # (read once: the meaning is compared below)
        if problem is not None:
            click.echo(f"gmodsctl: skipped {f}: {problem} (fix it first: a file that does "
                       "not parse is not formatted)", err=True)
            skipped += 1
            continue
        new = format_text(text, str(f))
        if new == text:
            continue
        if meaning != _meaning(new, f):   # never change what the file says
            click.echo(f"gmodsctl: skipped {f}: formatting would change its meaning (a "
                       "gmodsctl bug; please report it)", err=True)
            skipped += 1
            continue
        changed.append(f)
        if show_diff:
            click.echo("".join(difflib.unified_diff(text.splitlines(True), new.splitlines(True),
                                                    str(f), f"{f} (formatted)")), nl=False)
        if not check_only and not show_diff:
            write_atomically(f, ("\ufeff" if bom else "") + new)
    verb = "would change" if check_only or show_diff else "formatted"
    click.echo(f"{len(changed)} file(s) {verb}" + (": " + ", ".join(map(str, changed))
                                                   if changed else ""), err=True)
    raise SystemExit(1 if changed and check_only else 2 if skipped else 0)
