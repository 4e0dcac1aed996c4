"""Diagnostics are data: code, severity, span, message, hint. Renderers never decide
anything; they only format a list of these."""

from __future__ import annotations

from dataclasses import field, replace
from enum import StrEnum

from gmodsctl._dataclass import dataclass
from gmodsctl.model.span import NO_SPAN, Span


class Severity(StrEnum):
    ERROR = "error"      # the model is wrong; exit 1
    WARNING = "warning"  # probably wrong; exit 1 only with --strict
    NOTE = "note"        # informational


@dataclass(frozen=True, slots=True)
class Edit:
    """Replace the text at ``span`` (empty span: insert at its start) with ``text``."""

    span: Span
    text: str


@dataclass(frozen=True, slots=True)
class Fix:
    """A hint made mechanical: the editor offers it as a quick fix (``gmodsctl lsp``)."""

    title: str
    edits: tuple[Edit, ...]


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One finding: data that every renderer (text, JSON, SARIF, GitHub, the server) formats."""

    code: str
    severity: Severity
    message: str
    span: Span = NO_SPAN
    hint: str | None = None
    file: str = ""
    fixes: tuple[Fix, ...] = field(default=(), compare=False)

    def at(self, file: str) -> Diagnostic:
        return replace(self, file=file)

    @property
    def sort_key(self) -> tuple[str, int, int, str]:
        return (self.file, self.span.line, self.span.col, self.code)
