"""No text and no position makes the language server's analyses raise: broken, deep,
binary-looking or half-typed documents, and cursors anywhere (hypothesis)."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.lsp import model_doc as MD
from gmodsctl.lsp import trace_doc as TD
from gmodsctl.model.span import Span
from gmodsctl.report.diagnostics import Diagnostic, Severity

ROOT = Path(__file__).resolve().parents[2]
SPEC = (ROOT / "specs/ied.gmods").read_text()
TRACE = (ROOT / "examples/ied/patrol-and-reassign.trace").read_text()
HOSTILE = ["", "\x00\x01", "model m\n" + "goal A and {\n" * 300,
           "model m\nrole R { goodness = " + "(" * 3000 + "1" + ")" * 3000 + " }\n",
           "model m\nproperty P : always " + "not " * 3000 + "true\n",
           "model m\ngoal A(k)\ntrigger t(k, k, k) : A -> A\n" * 50, "\ufeffmodel m\n"]


def _exercise(doc: MD.ModelDoc, line: int, col: int) -> None:
    doc.diagnostics  # noqa: B018 - computing them must not raise
    MD.hover(doc, line, col)
    MD.definition(doc, line, col)
    MD.references(doc, line, col)
    MD.completion(doc, line, col)
    MD.document_symbols(doc)
    MD.code_actions(doc, Span(1, 1, line + 1, 1))
    try:
        MD.rename(doc, line, col, "zz")
    except MD.RenameError:
        pass


@settings(max_examples=60, deadline=None)
@given(st.integers(0, len(SPEC)), st.integers(0, 40), st.text(max_size=8),
       st.integers(-2, 200), st.integers(-2, 120))
def test_model_analyses_never_raise(cut: int, drop: int, junk: str, line: int,
                                    col: int) -> None:
    text = SPEC[:cut] + junk + SPEC[cut + drop:]
    _exercise(MD.ModelDoc(text), line, col)


def test_hostile_documents() -> None:
    for text in HOSTILE:
        doc = MD.ModelDoc(text)
        for line, col in ((1, 1), (2, 5), (3, 30), (999, 999)):
            _exercise(doc, line, col)


def _no_model(_: Path) -> Diagnostic:
    return Diagnostic("trace-model", Severity.ERROR, "absent")


@settings(max_examples=40, deadline=None)
@given(st.integers(0, len(TRACE)), st.integers(0, 30), st.text(max_size=6),
       st.integers(-1, 80), st.integers(-1, 90))
def test_trace_analyses_never_raise(cut: int, drop: int, junk: str, line: int,
                                    col: int) -> None:
    text = TRACE[:cut] + junk + TRACE[cut + drop:]
    path = str(ROOT / "examples/ied/x.trace")
    from gmodsctl.parse import parse_model_file

    model = parse_model_file(ROOT / "specs/ied.gmods")
    for loader in (lambda _: model, _no_model):
        doc = TD.TraceDoc(text, path, loader)
        doc.diagnostics  # noqa: B018
        TD.hover(doc, line, col)
        TD.completion(doc, max(line, 1), max(col, 1))
