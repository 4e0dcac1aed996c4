"""``gmodsctl check``: lint models like a compiler."""

from __future__ import annotations

from pathlib import Path

import click

from gmodsctl.check import cache
from gmodsctl.check.results import LintResult, selection_for
from gmodsctl.check.rules import RULES
from gmodsctl.cli.common import UsageFailure, collect_models, role_paths, roles_option, use_colour
from gmodsctl.model.suggest import did_you_mean
from gmodsctl.report.formats import render_github, render_json, render_sarif
from gmodsctl.report.text import render_diagnostic, summary_line


def _source_lines(path: Path) -> list[str] | None:
    """The lines of another file a diagnostic points into (None: not shown)."""
    try:
        if not path.is_file() or path.stat().st_size > 64 * 1024 * 1024:
            return None
        return path.read_bytes().decode("utf-8", errors="replace").splitlines()
    except OSError:
        return None


@click.command()
@click.argument("paths", nargs=-1, type=click.Path())
@click.option("--format", "fmt", type=click.Choice(["text", "json", "sarif", "github"]),
              default="text", show_default=True, help="Output format.")
@click.option("--strict", is_flag=True, help="Warnings fail the check too (exit 1).")
@click.option("--color/--no-color", "colour", default=None, help="Colour (default: on a tty).")
@click.option("--enable", "enable", multiple=True, metavar="CODE",
              help="Run a rule that is off by default (repeatable; `all` for every rule).")
@click.option("--disable", "disable", multiple=True, metavar="CODE",
              help="Switch a rule off (repeatable).")
@click.option("--no-cache", "no_cache", is_flag=True,
              help="Check every file afresh (by default an unchanged .gmods file gets its "
              "cached diagnostics; docs/cli.md).")
@roles_option
def check(paths: tuple[str, ...], fmt: str, strict: bool, colour: bool | None,
          enable: tuple[str, ...], disable: tuple[str, ...], roles: tuple[str, ...],
          no_cache: bool = False) -> None:
    """Lint .gmods and agentTool III .goal files (directories are searched for both).

    Exit 0: no errors; 1: errors (or warnings with --strict); 2: usage errors.
    """
    unknown = sorted(set(enable + disable) - set(RULES) - {"all"})
    if unknown:
        raise UsageFailure(f"unknown rule code '{unknown[0]}'{did_you_mean(unknown[0], RULES)}"
                           " (the codes: docs/rules.md)")
    files = collect_models(paths)
    results: list[LintResult] = []
    for f in files:
        try:
            selection = selection_for(f.resolve().parent).merged(frozenset(enable),
                                                                  frozenset(disable))
            if f.suffix == ".goal":
                from gmodsctl.check.lint import lint_at3

                results.append(lint_at3(f, role_paths(roles), selection.config()))
                continue
            data = f.read_bytes()
            found = None if no_cache else cache.lookup(data, f, selection)
            if found is None:
                from gmodsctl.check.lint import lint_bytes  # the parser, on a cache miss

                found = lint_bytes(data, str(f), selection.config())
                if not no_cache:
                    cache.store(data, f, selection, found)
            results.append(found)
        except OSError as err:
            raise UsageFailure(f"cannot open {f}: {err.strerror or err}") from None
    diags = [d for r in results for d in r.diagnostics]
    names = [r.path for r in results]
    if fmt == "json":
        click.echo(render_json(names, diags))
    elif fmt == "sarif":
        click.echo(render_sarif(names, diags, RULES))
    elif fmt == "github":
        text = render_github(diags)
        if text:
            click.echo(text)
    else:
        on = use_colour(colour)
        others: dict[str, list[str] | None] = {}
        for r in results:
            lines = r.text.splitlines() if r.text else None
            for d in r.diagnostics:
                # a diagnostic in a sibling file (an aT3 .role) shows that file's line
                shown = lines if not d.file or d.file == r.path else \
                    others.setdefault(d.file, _source_lines(Path(d.file)))
                click.echo(render_diagnostic(d, shown, on))
        errors = sum(r.errors for r in results)
        warnings = sum(r.warnings for r in results)
        click.echo(summary_line(len(results), errors, warnings,
                                sum(r.suppressed for r in results)))
    failed = any(r.errors for r in results) or (strict and any(r.warnings for r in results))
    raise SystemExit(1 if failed else 0)
