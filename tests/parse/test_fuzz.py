"""The linter never raises on any input: random text, random bytes, mutated specs."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from gmodsctl.check.lint import LintResult, lint_bytes, lint_text
from gmodsctl.check.rules import RULES
from gmodsctl.report.diagnostics import Severity
from tests.conftest import ROOT

SPEC_TEXTS = [p.read_text(encoding="utf-8") for p in sorted((ROOT / "specs").glob("*.gmods"))]
TOKENS = ["goal", "and", "or", "{", "}", "(", ")", "trigger", ":", "->", "-x", "model", "x",
          "precedes", "role", "=", "if", "then", "else", "let", "in", ",", '"s"', "1", "?",
          "[", "]", "agent", "agents", "..", "sum", "count", ".", "*", "/", "not"]


def well_formed(result: LintResult, path: str) -> None:
    """What every lint result must be: a model or an error (never neither), every
    diagnostic a known rule with its own severity, located in the file it names."""
    errors = [d for d in result.diagnostics if d.severity is Severity.ERROR]
    assert result.model is not None or errors, result.diagnostics
    for d in result.diagnostics:
        assert d.code in RULES, d.code
        assert d.severity is RULES[d.code].severity or d.code == "syntax"
        assert d.file == path and d.message and d.span.line >= 0


@given(st.text(max_size=300))
def test_random_text(text: str) -> None:
    result = lint_text(text, "fuzz.gmods")
    well_formed(result, "fuzz.gmods")
    assert lint_text(text, "fuzz.gmods").diagnostics == result.diagnostics  # deterministic


@given(st.binary(max_size=300))
def test_random_bytes(data: bytes) -> None:
    result = lint_bytes(data, "fuzz.gmods")
    well_formed(result, "fuzz.gmods")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        assert [d.code for d in result.diagnostics] == ["encoding"]


@given(st.lists(st.sampled_from(TOKENS), max_size=60))
def test_token_soup(tokens: list[str]) -> None:
    result = lint_text("model m\n" + " ".join(tokens), "soup.gmods")
    well_formed(result, "soup.gmods")


@given(st.sampled_from(SPEC_TEXTS), st.lists(st.tuples(st.integers(0, 10**6),
                                                        st.integers(0, 5),
                                                        st.sampled_from(TOKENS + ["", "\n"])),
                                              max_size=6))
def test_mutated_specs(text: str, edits: list[tuple[int, int, str]]) -> None:
    for pos, cut, insert in edits:
        pos %= max(len(text), 1)
        text = text[:pos] + insert + text[pos + cut:]
    result = lint_text(text, "mutant.gmods")
    for d in result.diagnostics:
        assert d.code and d.message and d.file == "mutant.gmods"
