"""Linting files: bytes -> text -> model -> diagnostics, with suppressions.

Never raises on bad input: every failure becomes exactly one file-level diagnostic.
"""

from __future__ import annotations

import gc
import re
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from gmodsctl import _regex
from gmodsctl.check.results import Config, LintResult, config_for
from gmodsctl.check.rules import RULES, diag
from gmodsctl.model import Model
from gmodsctl.model.span import Span
from gmodsctl.parse import LimitExceeded, ParseFailure, TooDeep, parse_model
from gmodsctl.report.diagnostics import Diagnostic

if TYPE_CHECKING:   # the rules are imported when a model is checked, not to decode or parse
    from gmodsctl.check.checkers import RuleCache

_IGNORE = _regex.compile(r"//\s*gmods:\s*ignore\[([^\]]*)\]")
_COMMENTS = _regex.compile(r"//[^\n]*|/\*.*?\*/", re.S)


def decode(data: bytes) -> tuple[str | None, Diagnostic | None]:
    """UTF-8 (with or without BOM) or one ``encoding`` diagnostic."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        return None, diag("encoding", "the file is UTF-16 (it starts with a UTF-16 byte order "
                          "mark); models must be UTF-8", Span(1, 1, 1, 2))
    if b"\x00" in data:
        return None, diag("encoding", "the file is binary (it contains NUL bytes), not a "
                          "model", Span(1, 1, 1, 2))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        before = data[: err.start]
        line = before.count(b"\n") + 1
        col = err.start - (before.rfind(b"\n") + 1) + 1
        return None, diag("encoding", f"the file is not valid UTF-8: byte "
                          f"0x{data[err.start]:02x} at offset {err.start} cannot be decoded",
                          Span(line, col, line, col + 1))
    return text.removeprefix("\ufeff"), None


def parse_text(text: str, parse: Callable[[str], Model] | None = None
               ) -> tuple[Model | None, Diagnostic | None]:
    """Text -> model, or the one diagnostic that says why not. ``parse`` is
    ``parse_model`` unless the caller keeps an IncrementalParser (the language server)."""
    if not _has_content(text):
        return None, diag("empty", "the file is empty: it holds no model", Span(1, 1, 1, 2),
                          "start the file with `model NAME`")
    try:
        m = (parse or parse_model)(text)
    except TooDeep as f:
        return None, diag("nesting", f.message, f.span, f.hint)
    except LimitExceeded as f:
        return None, diag("limit", f.message, f.span, f.hint)
    except ParseFailure as f:
        return None, diag("syntax", f.message, f.span, f.hint or _syntax_hint(f.message))
    except RecursionError:
        return None, diag("nesting", "the input is nested too deeply to parse", Span(1, 1, 1, 2))
    return m, None


def _has_content(text: str) -> bool:
    stripped = _COMMENTS.sub("", text) if "/" in text else text
    return bool(stripped.strip())


def _syntax_hint(message: str) -> str:
    if "expected 'model'" in message:
        return "every model file starts with `model NAME`"
    return "see docs/language.md for the grammar"


def suppressions(text: str) -> dict[int, set[str]]:
    """Line -> codes from ``// gmods: ignore[CODE, ...]``. A comment alone on its line
    also covers the next line."""
    out: dict[int, set[str]] = {}
    if "gmods:" not in text:
        return out
    for n, line in enumerate(text.splitlines(), start=1):
        m = _IGNORE.search(line)
        if not m:
            continue
        codes = {c.strip() for c in m.group(1).split(",") if c.strip()}
        out.setdefault(n, set()).update(codes)
        if line[: m.start()].strip() == "":
            out.setdefault(n + 1, set()).update(codes)
    return out


def lint_text(text: str, path: str = "<input>", config: Config | None = None,
              parse: Callable[[str], Model] | None = None,
              cache: RuleCache | None = None) -> LintResult:
    """``parse`` and ``cache``: the language server's per-document IncrementalParser and
    RuleCache (an edit re-parses and re-checks only what it can change).

    The collector is paused throughout, as the parser and the checks each pause it: one
    pause for both, so that the parse's objects are not walked between the two (the
    collection that the first allocation after a pause makes walks everything made in
    it: 40-60 ms at 10,000 goals)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        m, problem = parse_text(text, parse)
        if problem is not None:
            return LintResult(path, [problem.at(path)], None, text)
        assert m is not None
        from gmodsctl.check.checkers import check_model

        found = check_model(m, cache)
        return apply_config(LintResult(path, [d.at(path) for d in found], m, text), config)
    finally:
        if was_enabled:
            gc.enable()


def lint_bytes(data: bytes, path: str, config: Config | None = None) -> LintResult:
    text, problem = decode(data)
    if problem is not None:
        return LintResult(path, [problem.at(path)])
    assert text is not None
    return lint_text(text, path, config)


def lint_file(path: Path, config: Config | None = None) -> LintResult:
    """Raises OSError when the file cannot be read (a usage error for the CLI)."""
    data = path.read_bytes()
    if config is None:
        config = config_for(path.resolve().parent)
    return lint_bytes(data, str(path), config)


def apply_config(result: LintResult, config: Config | None) -> LintResult:
    ignores = suppressions(result.text)
    config = config or Config()
    kept: list[Diagnostic] = []
    for d in result.diagnostics:
        codes = ignores.get(d.span.line, set())
        if not config.active(d.code):
            rule = RULES.get(d.code)
            result.suppressed += int(rule is None or rule.default)  # a switched-off rule
            continue
        if d.code in codes or "all" in codes:
            result.suppressed += 1
            continue
        kept.append(d)
    kept.sort(key=lambda d: d.sort_key)
    result.diagnostics = kept
    return result


def lint_at3(path: Path, roles: list[Path] | None = None,
             config: Config | None = None) -> LintResult:
    """An agentTool III ``.goal`` model (and its ``.role`` files): import problems, or the
    imported model's diagnostics at the XML's lines. Raises OSError like lint_file."""
    from gmodsctl.at3 import At3Failure, load_at3  # only for .goal files (XML readers)

    data = path.read_bytes()
    text = data.decode("utf-8", errors="replace")
    if config is None:
        config = config_for(path.resolve().parent)
    try:
        m = load_at3(path, roles)
    except At3Failure as err:
        return LintResult(str(path), err.diagnostics, None, text)
    from gmodsctl.check.checkers import check_model

    found = [at3_terms(m, d if d.file else d.at(str(path))) for d in check_model(m)]
    return apply_config(LintResult(str(path), found, m, text), config)


def at3_terms(m: Model, d: Diagnostic) -> Diagnostic:
    """A diagnostic on an aT3 file in the user's terms (issue 25): a goal, key, trigger,
    role or capability named as the file spells it ('Receive Orders', not the
    identifier 'ReceiveOrders' the import made of it)."""
    names: dict[str, str] = {}
    for g in m.goals:
        names[g.name] = dict(g.meta).get("label", g.name)
        for p in g.params:
            names.setdefault(p.name, dict(p.meta).get("label", p.name))
    for t in m.triggers:
        names.setdefault(t.event, dict(t.meta).get("label", t.event))
    for r in m.roles:
        names.setdefault(r.name, dict(r.meta).get("label", r.name))
    for c in m.capabilities:
        names.setdefault(c.name, dict(c.meta).get("label", c.name))
    spelled = {k: v for k, v in names.items() if k != v}
    if not spelled:   # quick fixes edit .gmods text; on XML they would not apply
        return replace(d, fixes=())
    pattern = _regex.compile("'(" + "|".join(re.escape(k) for k in sorted(spelled, key=len,
                                                                       reverse=True)) + ")'")

    def words(text: str | None) -> str | None:
        return None if text is None else pattern.sub(lambda x: f"'{spelled[x.group(1)]}'", text)
    return replace(d, message=words(d.message) or d.message, hint=words(d.hint), fixes=())


__all__ = ["Config", "LintResult", "apply_config", "config_for", "decode", "lint_at3",
           "lint_bytes", "lint_file", "lint_text", "parse_text", "suppressions"]
