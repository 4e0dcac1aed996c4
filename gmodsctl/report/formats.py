"""Machine formats of the same diagnostic list: JSON, SARIF 2.1.0, GitHub annotations.

JSON schema (documented in docs/cli.md): ``{"version": 1, "tool": "gmodsctl",
"files": [path...], "summary": {...}, "diagnostics": [{code, severity, file, line,
column, end_line, end_column, message, hint}]}``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

from gmodsctl import __version__
from gmodsctl.report.diagnostics import Diagnostic, Severity

SARIF_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
DEFAULT_DOCS = "https://github.com/gmodsctl/gmodsctl/blob/main/docs"
"""Used when the installed package names no ``Documentation`` URL (pyproject.toml's
``[project.urls]`` is where a fork or mirror sets its own)."""


def docs_url() -> str:
    """The project's documentation: ``GMODSCTL_DOCS_URL``, else the package metadata's
    ``Project-URL: Documentation``, else :data:`DEFAULT_DOCS` (SARIF's informationUri and
    every rule's helpUri start with it; both must be absolute URIs)."""
    import os

    env = os.environ.get("GMODSCTL_DOCS_URL")
    if env:
        return env.rstrip("/")
    try:
        from importlib.metadata import PackageNotFoundError, metadata

        for entry in metadata("gmodsctl").get_all("Project-URL") or []:
            label, _, url = entry.partition(",")
            if label.strip().lower() == "documentation" and url.strip():
                return str(url).strip().rstrip("/")
    except (ImportError, PackageNotFoundError):
        pass
    return DEFAULT_DOCS


def rule_anchor(code: str) -> str:
    """The anchor of ``## CODE`` in docs/rules.md, as GitHub and most renderers make it."""
    return "".join(c for c in code.lower() if c.isalnum() or c in "-_")


def _help_uri(docs: str, code: str, is_rule: bool) -> str:
    """A check rule's section of docs/rules.md; a property's docs/properties.md; the
    verifier's own results docs/verifier.md."""
    if is_rule:
        return f"{docs}/rules.md#{rule_anchor(code)}"
    return f"{docs}/properties.md" if code.startswith("property/") else f"{docs}/verifier.md"


def artifact_uri(path: str) -> str:
    """A file as a SARIF artifact URI: relative paths stay relative (the checkout's root is
    the base, as code scanning expects); absolute ones become ``file://`` URIs."""
    from pathlib import PurePosixPath, PureWindowsPath
    from urllib.parse import quote

    if PureWindowsPath(path).is_absolute() and not path.startswith("/"):
        return PureWindowsPath(path).as_uri()
    posix = path.replace("\\", "/")
    if PurePosixPath(posix).is_absolute():
        return PurePosixPath(posix).as_uri()
    return quote(posix)


def diagnostic_json(d: Diagnostic) -> dict[str, Any]:
    return {"code": d.code, "severity": d.severity.value, "file": d.file,
            "line": d.span.line, "column": d.span.col, "end_line": d.span.end_line,
            "end_column": d.span.end_col, "message": d.message, "hint": d.hint}


def render_json(files: Sequence[str], diags: Sequence[Diagnostic]) -> str:
    errors = sum(d.severity is Severity.ERROR for d in diags)
    warnings = sum(d.severity is Severity.WARNING for d in diags)
    doc = {"version": 1, "tool": "gmodsctl", "files": list(files),
           "summary": {"files": len(files), "errors": errors, "warnings": warnings},
           "diagnostics": [diagnostic_json(d) for d in diags]}
    return json.dumps(doc, indent=2, ensure_ascii=False)


_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.NOTE: "note"}


class RuleInfo(Protocol):
    """What SARIF says of a rule (``gmodsctl.check.rules.Rule`` is one; the renderer is
    given the catalogue, so the report layer does not import the checker)."""

    @property
    def summary(self) -> str: ...
    @property
    def fix(self) -> str: ...
    @property
    def severity(self) -> Severity: ...


def render_sarif(files: Sequence[str], diags: Sequence[Diagnostic],
                 catalogue: Mapping[str, RuleInfo] | None = None) -> str:
    RULES: Mapping[str, RuleInfo] = catalogue or {}
    used = sorted({d.code for d in diags})
    docs = docs_url()
    rules = [{"id": code,
              "shortDescription": {"text": RULES[code].summary if code in RULES else code},
              "help": {"text": RULES[code].fix if code in RULES else ""},
              "helpUri": _help_uri(docs, code, code in RULES),
              "defaultConfiguration": {"level": _LEVEL[RULES[code].severity]
                                       if code in RULES else "error"}}
             for code in used]
    index = {code: i for i, code in enumerate(used)}
    results = []
    for d in diags:
        region: dict[str, int] = {}
        if d.span.line:
            region = {"startLine": d.span.line, "startColumn": max(d.span.col, 1),
                      "endLine": max(d.span.end_line, d.span.line),
                      "endColumn": max(d.span.end_col, 1)}
        loc: dict[str, Any] = {"artifactLocation": {"uri": artifact_uri(d.file)}}
        if region:
            loc["region"] = region
        msg = d.message + (f" (hint: {d.hint})" if d.hint else "")
        results.append({"ruleId": d.code, "ruleIndex": index[d.code],
                        "level": _LEVEL[d.severity], "message": {"text": msg},
                        "locations": [{"physicalLocation": loc}]})
    doc = {"$schema": SARIF_SCHEMA, "version": "2.1.0",
           "runs": [{"tool": {"driver": {"name": "gmodsctl", "version": __version__,
                                         "informationUri": docs,
                                         "rules": rules}},
                     "artifacts": [{"location": {"uri": artifact_uri(f)}} for f in files],
                     "results": results}]}
    return json.dumps(doc, indent=2, ensure_ascii=False)


def _escape_data(s: str) -> str:
    return s.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_prop(s: str) -> str:
    return _escape_data(s).replace(":", "%3A").replace(",", "%2C")


def render_github(diags: Sequence[Diagnostic]) -> str:
    lines = []
    for d in diags:
        kind = {Severity.ERROR: "error", Severity.WARNING: "warning",
                Severity.NOTE: "notice"}[d.severity]
        props = [f"file={_escape_prop(d.file)}"]
        if d.span.line:
            props += [f"line={d.span.line}", f"col={d.span.col}",
                      f"endLine={d.span.end_line}", f"endColumn={d.span.end_col}"]
        props.append(f"title={_escape_prop('gmodsctl ' + d.code)}")
        text = d.message + (f" (hint: {d.hint})" if d.hint else "")
        lines.append(f"::{kind} {','.join(props)}::{_escape_data(text)}")
    return "\n".join(lines)
