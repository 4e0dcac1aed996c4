"""Trace lines: what the fast path and the grammar both read from a line."""

from __future__ import annotations


def strip_comment(line: str) -> str:
    """The line without a trailing ``//`` comment (not inside a string)."""
    if "//" not in line:
        return line.strip()
    quoted = False
    i = 0
    while i < len(line):
        ch = line[i]
        if ch == "\\" and quoted:
            i += 2
            continue
        if ch == '"':
            quoted = not quoted
        elif not quoted and line.startswith("//", i):
            return line[:i].strip()
        i += 1
    return line.strip()
