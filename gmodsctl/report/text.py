"""Compiler-style text: ``path:line:col: severity[code]: message``, the source line,
a caret underline, and the hint. Colour only when asked (a terminal)."""

from __future__ import annotations

from collections.abc import Sequence

import click

from gmodsctl.report.diagnostics import Diagnostic, Severity

_COLOURS = {Severity.ERROR: "red", Severity.WARNING: "yellow", Severity.NOTE: "cyan"}


def render_diagnostic(d: Diagnostic, source_lines: Sequence[str] | None, colour: bool) -> str:
    sev = click.style(d.severity.value, fg=_COLOURS[d.severity], bold=True) if colour \
        else d.severity.value
    loc = f"{d.file}:{d.span.line}:{d.span.col}" if d.span.line else d.file
    head = f"{loc}: {sev}[{d.code}]: {d.message}"
    out = [head]
    if source_lines is not None and 0 < d.span.line <= len(source_lines):
        raw = source_lines[d.span.line - 1].rstrip("\n")
        src = raw.expandtabs(4)
        gutter = str(d.span.line)
        pad = " " * len(gutter)

        def shown_col(col: int) -> int:
            """A span's column counts a tab as one character (as editors' positions do);
            the line is shown with tabs expanded, so the caret goes where the text is."""
            return len(raw[:max(col, 1) - 1].expandtabs(4)) + 1
        start = shown_col(d.span.col)
        if d.span.end_line == d.span.line and d.span.end_col > d.span.col:
            end = shown_col(d.span.end_col)
        elif d.span.end_line > d.span.line:
            end = len(src) + 1
        else:
            end = start + 1
        if len(src) > 120:  # show a window around the span of a long line
            lo = max(start - 40, 0)
            shown = src[lo: lo + 100]
            prefix = "..." if lo else ""
            src = prefix + shown + ("..." if lo + 100 < len(src) else "")
            start, end = start - lo + len(prefix), min(end, lo + 101) - lo + len(prefix)
        end = min(max(end, start + 1), max(len(src) + 1, start + 1))
        marks = " " * (start - 1) + "^" + "~" * (end - start - 1)
        if colour:
            marks = click.style(marks, fg=_COLOURS[d.severity], bold=True)
        out.append(f" {gutter} | {src}")
        out.append(f" {pad} | {marks}")
    if d.hint:
        out.append(f"  = hint: {d.hint}")
    return "\n".join(out)


def summary_line(files: int, errors: int, warnings: int, suppressed: int = 0) -> str:
    def plural(n: int, word: str) -> str:
        return f"{n} {word}{'' if n == 1 else 's'}"

    line = f"{plural(files, 'file')} checked: {plural(errors, 'error')}, " \
           f"{plural(warnings, 'warning')}"
    if suppressed:
        line += f" ({suppressed} suppressed)"
    return line
