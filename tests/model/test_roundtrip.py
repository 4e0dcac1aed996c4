"""``parse(print(m)) == m`` for arbitrary models, and printing is a fixpoint."""

from __future__ import annotations

from hypothesis import given

from gmodsctl.model import expr as E
from gmodsctl.model.printer import expr_text, model_text
from gmodsctl.parse import parse_model
from tests.conftest import ROOT
from tests.model.strategies import exprs, models


@given(models())
def test_print_parse_roundtrip(m: object) -> None:
    text = model_text(m)  # type: ignore[arg-type]
    again = parse_model(text)
    assert again == m
    assert model_text(again) == text


@given(exprs())
def test_expression_roundtrip(e: E.Expr) -> None:
    text = f"model x\npmf p moderates a = {expr_text(e)}\n"
    assert parse_model(text).pmfs[0].body == e


def test_specs_roundtrip() -> None:
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model(path.read_text(encoding="utf-8"))
        assert parse_model(model_text(m)) == m, path


def test_precedence_is_kept() -> None:
    m = parse_model("model x\npmf p moderates a = (1 - 2) - 3 * (4 + 5) ? 6\n")
    body = m.pmfs[0].body
    assert expr_text(body) == "1 - 2 - 3 * (4 + 5) ? 6"
    assert isinstance(body, E.Binary) and isinstance(body.right, E.Binary)
    assert isinstance(body.right.right, E.Default)
    m2 = parse_model("model x\npmf p moderates a = 1 - (2 - 3)\n")
    assert expr_text(m2.pmfs[0].body) == "1 - (2 - 3)"
