"""Helpers shared by CLI commands: collecting model files, colour, usage errors."""

from __future__ import annotations

import os
import sys
from pathlib import Path


class UsageFailure(Exception):
    """A usage error or a file that cannot be opened: exit 2, one line, no traceback."""


def collect_models(paths: tuple[str, ...], suffix: str = ".gmods") -> list[Path]:
    """Files as given; directories searched recursively for ``*.gmods`` (sorted)."""
    if not paths:
        raise UsageFailure("no paths given (try: gmodsctl check specs/)")
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found = sorted(q for q in p.rglob(f"*{suffix}") if q.is_file())
            if not found:
                raise UsageFailure(f"no {suffix} files under {raw}")
            out.extend(found)
        elif p.exists():
            out.append(p)
        else:
            raise UsageFailure(f"cannot open {raw}: no such file or directory")
    return out


def use_colour(flag: bool | None) -> bool:
    if flag is not None:
        return flag
    if os.environ.get("NO_COLOR"):
        return False
    return sys.stdout.isatty()
