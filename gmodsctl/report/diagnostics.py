"""Diagnostics are data: code, severity, span, message, hint. Renderers never decide
anything; they only format a list of these."""

from __future__ import annotations

from dataclasses import field, replace
from enum import StrEnum

from gmodsctl._dataclass import dataclass
from gmodsctl.model.lines import VIRTUAL, LineMap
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

    def relocated(self, lm: LineMap) -> Diagnostic:
        """Its read lines text lines again (gmodsctl/model/lines.py: the language
        server's models): the span, the fixes' edits, a line the message names."""
        fixes = self.fixes
        if fixes:
            fixes = tuple(Fix(f.title, tuple(Edit(lm.span(e.span), e.text) for e in f.edits))
                          for f in fixes)
        elif self.span[0] < VIRTUAL and self.span[2] < VIRTUAL and \
                "line" not in self.message and not (self.hint and "line" in self.hint):
            return self
        return replace(self, span=lm.span(self.span), message=lm.text(self.message),
                       hint=lm.text(self.hint) if self.hint else self.hint, fixes=fixes)

    @property
    def sort_key(self) -> tuple[str, int, int, str]:
        return (self.file, self.span.line, self.span.col, self.code)
