"""A result cache for ``gmodsctl check``: a file whose bytes, rule selection and gmodsctl
installation are unchanged gets its diagnostics back without parsing (what pre-commit,
CI re-runs and editors on save do all day). Like ruff's and mypy's caches.

Key: sha256 of the file's bytes, the path's kind, the selection (enable/disable), and a
digest of the installed gmodsctl (version, and the size and mtime of every ``.py`` and
``.lark`` file of the package, so an edited checkout never reads stale results). Entries
live in ``$XDG_CACHE_HOME/gmodsctl/check`` (or ``~/.cache``); a cache that cannot be read
or written is simply not used; ``check --no-cache``, ``GMODSCTL_NO_RESULT_CACHE=1`` or
``GMODSCTL_NO_CACHE=1`` (which also turns off the grammar cache) turn it off. Only ``.gmods``
files are cached (an agentTool III model also depends on its role files).
"""

from __future__ import annotations

import hashlib
import json
import os
from functools import cache
from pathlib import Path

from gmodsctl import __version__
from gmodsctl.check.results import Config, LintResult
from gmodsctl.model.span import Span
from gmodsctl.report.diagnostics import Diagnostic, Severity

_FORMAT = 1
MAX_ENTRIES = 2000
"""When the folder holds more entries than this, the oldest half is removed."""


def folder() -> Path | None:
    if os.environ.get("GMODSCTL_NO_CACHE") or os.environ.get("GMODSCTL_NO_RESULT_CACHE"):
        return None
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "gmodsctl" / "check"


@cache
def tool_digest() -> str:
    """The installed gmodsctl: its version and the stat of each source and grammar file."""
    h = hashlib.sha256(f"{_FORMAT}\0{__version__}".encode())
    pkg = Path(__file__).resolve().parent.parent
    for root in (pkg, pkg.parent / "grammar"):
        if not root.is_dir():
            continue
        for dirpath, dirnames, files in os.walk(root):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            for name in sorted(files):
                if name.endswith((".py", ".lark")):
                    st = os.stat(os.path.join(dirpath, name))
                    h.update(f"{dirpath}/{name}\0{st.st_mtime_ns}\0{st.st_size}\0".encode())
    return h.hexdigest()


def key(data: bytes, path: Path, config: Config) -> str:
    sel = f"{sorted(config.disable)}\0{sorted(config.enable)}\0{path.suffix}"
    h = hashlib.sha256(f"{tool_digest()}\0{sel}\0".encode())
    h.update(data)
    return h.hexdigest()


def lookup(data: bytes, path: Path, config: Config) -> LintResult | None:
    """The cached result of linting ``data`` as ``path``, or None (a miss)."""
    where = folder()
    if where is None or path.suffix != ".gmods":
        return None
    try:
        raw = json.loads((where / f"{key(data, path, config)}.json").read_text("utf-8"))
        diags = [Diagnostic(d["code"], Severity(d["severity"]), d["message"], Span(*d["span"]),
                            d["hint"], str(path)) for d in raw["diagnostics"]]
        # the source lines are shown only when the file decoded (as lint_bytes does)
        text = data.decode("utf-8").removeprefix("\ufeff") if raw["text"] else ""
        return LintResult(str(path), diags, None, text, int(raw["suppressed"]))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def store(data: bytes, path: Path, config: Config, result: LintResult) -> None:
    where = folder()
    if where is None or path.suffix != ".gmods":
        return
    entry = {"diagnostics": [{"code": d.code, "severity": d.severity.value,
                              "message": d.message, "hint": d.hint,
                              "span": [d.span.line, d.span.col, d.span.end_line,
                                       d.span.end_col]} for d in result.diagnostics],
             "suppressed": result.suppressed, "text": bool(result.text)}
    try:
        where.mkdir(parents=True, exist_ok=True)
        name = where / f"{key(data, path, config)}.json"
        tmp = name.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(entry), encoding="utf-8")
        os.replace(tmp, name)
        _prune(where)
    except OSError:
        return


def _prune(where: Path) -> None:
    entries = list(where.glob("*.json"))
    if len(entries) <= MAX_ENTRIES:
        return
    entries.sort(key=lambda p: p.stat().st_mtime)
    for p in entries[:len(entries) // 2]:
        p.unlink(missing_ok=True)
