"""Helpers shared by CLI commands: collecting model files, colour, usage errors."""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

F = TypeVar("F", bound=Callable[..., Any])


class UsageFailure(Exception):
    """A usage error or a file that cannot be opened: exit 2, one line, no traceback."""


MODEL_SUFFIXES = (".gmods", ".goal")
"""Model files: the language, and agentTool III goal models (with their .role files)."""


def roles_option(f: F) -> F:
    """``--roles FILE.role`` for commands that read a model (an aT3 ``.goal`` file)."""
    return click.option("--roles", "roles", multiple=True, type=click.Path(),
                        metavar="FILE.role",
                        help="agentTool III role models for a .goal model (default: the "
                        "sibling ...RoleModel.role, if any). Repeatable.")(f)


def role_paths(roles: tuple[str, ...]) -> list[Path] | None:
    return [Path(r) for r in roles] if roles else None


class _PositiveSeconds(click.ParamType):  # type: ignore[type-arg]
    """A finite number of seconds above zero (``nan``, ``inf`` and ``0`` are usage errors)."""

    name = "seconds"

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> float:
        try:
            x = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number of seconds", param, ctx)
        if not math.isfinite(x) or x <= 0 or x > 86400 * 365:
            self.fail(f"{value!r} is not a finite positive number of seconds", param, ctx)
        return x


POSITIVE_SECONDS = _PositiveSeconds()


def check_writable(raw: str, option: str) -> None:
    """A file path the command will write: not a folder, in a folder that can be written."""
    p = Path(raw)
    if p.is_dir():
        raise UsageFailure(f"{option} {raw} is a folder, not a file")
    parent = p.parent if str(p.parent) else Path(".")
    if parent.exists() and not os.access(parent, os.W_OK):
        raise UsageFailure(f"{option} {raw}: the folder {parent} cannot be written")
    if p.exists() and not os.access(p, os.W_OK):
        raise UsageFailure(f"{option} {raw} cannot be written")


MAX_MODEL_BYTES = 64 * 1024 * 1024
"""The largest model file a command reads (docs/language.md, Limits)."""


MAX_TRACE_BYTES = 1024 * 1024 * 1024
"""The largest trace file a command reads (a million-line trace is about 35 MB)."""


def read_input(raw: str | Path, limit: int = MAX_MODEL_BYTES) -> bytes:
    """A file a command reads: a regular file (never a FIFO or a device: they could block
    or never end) of at most ``limit`` bytes; otherwise a usage error."""
    import stat as _stat

    p = Path(raw)
    try:
        st = p.stat()
        if not _stat.S_ISREG(st.st_mode):
            raise UsageFailure(f"{p} is not a regular file")
        if st.st_size > limit:
            raise UsageFailure(f"{p} is larger than {limit // 2**20} MiB, the limit for "
                               "this kind of file")
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as f:
            data = f.read(limit + 1)
    except OSError as err:
        raise UsageFailure(f"cannot open {raw}: {err.strerror or err}") from None
    if len(data) > limit:
        raise UsageFailure(f"{p} is larger than {limit // 2**20} MiB")
    return data


def check_model_file(p: Path) -> None:
    """A model path must be a regular file within the size limit (``/dev/zero`` is not)."""
    if p.exists() and not p.is_file():
        raise UsageFailure(f"{p} is not a regular file")
    if p.exists() and p.stat().st_size > MAX_MODEL_BYTES:
        raise UsageFailure(f"{p} is larger than {MAX_MODEL_BYTES // 2**20} MiB, the limit for "
                           "a model file")


def collect_models(paths: tuple[str, ...], suffix: str | tuple[str, ...] = MODEL_SUFFIXES
                   ) -> list[Path]:
    """Files as given; directories searched recursively for model files (sorted)."""
    if not paths:
        raise UsageFailure("no paths given (try: gmodsctl check specs/)")
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            suffixes = (suffix,) if isinstance(suffix, str) else suffix
            found = sorted(q for q in p.rglob("*") if q.is_file() and q.suffix in suffixes)
            if not found:
                raise UsageFailure(f"no {' or '.join(suffixes)} files under {raw}")
            for q in found:   # the limits hold for files found in a folder too (issue 28)
                check_model_file(q)
            out.extend(found)
        elif p.exists():
            check_model_file(p)
            out.append(p)
        else:
            raise UsageFailure(f"cannot open {raw}: no such file or directory")
    return out


def use_colour(flag: bool | None) -> bool:
    if flag is not None:
        return flag
    if os.environ.get("NO_COLOR"):
        return False
    return sys.stdout is not None and sys.stdout.isatty()    # None: stdout closed (`>&-`)


def role_model_option(f: F) -> F:
    """The same as ``--roles``, for ``render`` (whose ``--roles`` draws the role model)."""
    return click.option("--role-model", "role_model", multiple=True, type=click.Path(),
                        metavar="FILE.role",
                        help="agentTool III role models for a .goal model (default: the "
                        "sibling ...RoleModel.role, if any). Repeatable.")(f)
