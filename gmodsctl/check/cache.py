"""A result cache for ``gmodsctl check``: a file whose bytes, rule selection and gmodsctl
installation are unchanged gets its diagnostics back without parsing (what pre-commit,
CI re-runs and editors on save do all day). Like ruff's and mypy's caches.

Key: sha256 of the file's bytes, the path's kind, where the rule selection comes from (the
command line's codes and the nearest pyproject.toml's path and bytes: a hit parses no
TOML), and a digest of the installed gmodsctl (version, and the size and mtime of every ``.py`` and
``.lark`` file of the package, so an edited checkout never reads stale results). Entries
live in ``$XDG_CACHE_HOME/gmodsctl/check`` (or ``~/.cache``), sealed with this user's key
(:mod:`gmodsctl.parse.store`: an entry planted or restored from elsewhere is a miss, and a
sealed entry of the wrong shape is a miss too); a cache that cannot be read or written,
or a folder others can write, is simply not used; ``check --no-cache``,
``GMODSCTL_NO_RESULT_CACHE=1`` or ``GMODSCTL_NO_CACHE=1`` (which also turns off the
grammar cache) turn it off. Only ``.gmods``
files are cached (an agentTool III model also depends on its role files).
"""

from __future__ import annotations

import json
import os
from functools import cache
from pathlib import Path

from gmodsctl import __version__
from gmodsctl._digest import sha256
from gmodsctl.check.results import LintResult, Selection
from gmodsctl.model.span import Span
from gmodsctl.parse import store as sealed
from gmodsctl.report.diagnostics import Diagnostic, Severity

_FORMAT = 2
MAX_ENTRIES = 2000
"""When the folder holds more entries than this, the oldest half is removed."""


def folder() -> Path | None:
    if os.environ.get("GMODSCTL_NO_CACHE") or os.environ.get("GMODSCTL_NO_RESULT_CACHE"):
        return None
    return sealed.cache_dir("check")


def digest_files() -> list[Path]:
    """Every file whose change can change a check's output: the package's sources and
    the grammars (``gmodsctl/grammar`` in a wheel, ``grammar/`` beside an editable
    checkout), in a fixed order."""
    return [Path(p) for p, _ in _digest_entries()]


def _digest_entries() -> list[tuple[str, os.stat_result]]:
    """:func:`digest_files` with their stat, by ``os.scandir`` (one listing per folder,
    no path objects: the walk is 1 ms of every start, not 4; issue 24, target 2). The
    order is ``os.walk``'s, top-down with sorted names: a folder's files, then its
    sub-folders."""
    pkg = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
    out: list[tuple[str, os.stat_result]] = []

    def walk(folder: str) -> None:
        try:
            with os.scandir(folder) as it:
                entries = sorted(it, key=lambda e: e.name)
        except OSError:
            return
        subs = []
        for e in entries:
            if e.is_dir():          # (a link to a folder is listed, not entered: os.walk's
                if e.name != "__pycache__" and not e.is_symlink():   # followlinks=False)
                    subs.append(e.path)
            elif e.name.endswith((".py", ".lark")):
                out.append((e.path, e.stat()))
        for sub in subs:
            walk(sub)

    for root in (pkg, os.path.join(os.path.dirname(pkg), "grammar")):
        if os.path.isdir(root):
            walk(root)
    return out


@cache
def tool_digest() -> str:
    """The installed gmodsctl: its version and the stat of each file of
    :func:`digest_files`."""
    h = sha256(f"{_FORMAT}\0{__version__}".encode())
    h.update("".join(f"{path}\0{st.st_mtime_ns}\0{st.st_size}\0"
                     for path, st in _digest_entries()).encode())
    return h.hexdigest()


def key(data: bytes, path: Path, selection: Selection) -> str:
    """The entry's name: the file's bytes and kind, the installed gmodsctl, and where the
    rule selection comes from (the pyproject.toml's path and bytes, the command line's
    codes), so a hit needs no TOML parsed."""
    sel = (f"{selection.source}\0{sha256(selection.data).hexdigest()}\0"
           f"{sorted(selection.disable)}\0{sorted(selection.enable)}\0{path.suffix}")
    h = sha256(f"{tool_digest()}\0{sel}\0".encode())
    h.update(data)
    return h.hexdigest()


def lookup(data: bytes, path: Path, selection: Selection) -> LintResult | None:
    """The cached result of linting ``data`` as ``path``, or None (a miss)."""
    where = folder()
    if where is None or path.suffix != ".gmods":
        return None
    k = key(data, path, selection)
    payload = sealed.read_sealed(where / f"{k}.json", f"check {k}")
    if payload is None:
        return None
    try:
        raw = json.loads(payload.decode("utf-8"))
        entry = _entry(raw)
    except ValueError:
        return None
    if entry is None:
        return None
    diags = [Diagnostic(code, Severity(sev), msg, Span(*span), hint, str(path))
             for code, sev, msg, hint, span in entry[0]]
    # the source lines are shown only when the file decoded (as lint_bytes does)
    try:
        text = data.decode("utf-8").removeprefix("\ufeff") if entry[1] else ""
    except UnicodeDecodeError:
        return None
    return LintResult(str(path), diags, None, text, entry[2])


_SEVERITIES = frozenset(s.value for s in Severity)
Row = tuple[str, str, str, str | None, tuple[int, int, int, int]]


def _entry(raw: object) -> tuple[list[Row], bool, int] | None:
    """The entry's rows when every field has its type, else None (a miss, never an
    internal error)."""
    if not isinstance(raw, dict) or set(raw) != {"diagnostics", "suppressed", "text"}:
        return None
    diags, suppressed, text = raw["diagnostics"], raw["suppressed"], raw["text"]
    if not isinstance(diags, list) or not isinstance(text, bool) or \
            type(suppressed) is not int or suppressed < 0:
        return None
    rows: list[Row] = []
    for d in diags:
        if not isinstance(d, dict) or set(d) != {"code", "severity", "message", "hint",
                                                   "span"}:
            return None
        code, sev, msg, hint, span = d["code"], d["severity"], d["message"], d["hint"], \
            d["span"]
        if not (isinstance(code, str) and sev in _SEVERITIES and isinstance(msg, str)
                and (hint is None or isinstance(hint, str)) and isinstance(span, list)
                and len(span) == 4 and all(type(x) is int and x >= 0 for x in span)):
            return None
        rows.append((code, sev, msg, hint, (span[0], span[1], span[2], span[3])))
    return rows, text, suppressed


def store(data: bytes, path: Path, selection: Selection, result: LintResult) -> None:
    where = folder()
    if where is None or path.suffix != ".gmods":
        return
    entry = {"diagnostics": [{"code": d.code, "severity": d.severity.value,
                              "message": d.message, "hint": d.hint,
                              "span": [d.span.line, d.span.col, d.span.end_line,
                                       d.span.end_col]} for d in result.diagnostics],
             "suppressed": result.suppressed, "text": bool(result.text)}
    k = key(data, path, selection)
    if sealed.write_sealed(where / f"{k}.json", f"check {k}", json.dumps(entry).encode()):
        try:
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
