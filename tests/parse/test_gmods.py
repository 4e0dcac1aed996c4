"""The reference syntax of the language issue parses and means what its comments say."""

from __future__ import annotations

import pytest

from gmodsctl.check.lint import lint_bytes, lint_text
from gmodsctl.model import expr as E
from gmodsctl.parse import ParseFailure, parse_model
from tests.conftest import ROOT

IED = (ROOT / "specs/ied.gmods").read_text(encoding="utf-8")
CMS = (ROOT / "specs/cms.gmods").read_text(encoding="utf-8")


def test_ied_tree_and_triggers() -> None:
    m = parse_model(IED)
    assert m.name == "ied" and m.title == "IED detection system (Fig. 5.7)"
    assert m.root is not None and m.root.name == "MonitorIEDs"
    assert m.goal("MonitorIEDs").decomposition == "and"
    assert m.goal("IdentifyObject").decomposition == "or"
    assert m.goal("PatrolArea").keys == ("area", "sector")
    assert m.parent("PatrolArea") == "MonitorArea"
    assert list(m.ancestors("PatrolArea")) == ["MonitorArea", "MonitorIEDs"]
    assert m.descendants("MonitorArea") == ["DivideArea", "PatrolArea"]
    stop = [t for t in m.triggers if t.event == "stop"][0]
    assert not stop.positive and stop.keys == ("area",) and stop.target == "MonitorArea"
    uncertain = [t for t in m.triggers if t.event == "uncertain"][0]
    assert uncertain.keys == () and uncertain.positive
    assert [(p.before, p.after) for p in m.precedes] == [("DivideArea", "PatrolArea")]
    assert m.is_triggered("PatrolArea") and not m.is_triggered("DivideArea")
    assert m.common_ancestor("PatrolArea", "DefuseIED") == "MonitorIEDs"


def test_ied_organization() -> None:
    m = parse_model(IED)
    fatigue = m.attribute_index["fatigue"]
    assert (fatigue.kind, fatigue.better) == ("quality", "lower")
    patroller = m.role_index["Patroller"]
    assert patroller.requires == ("movement", "detection")
    assert patroller.contains == (("avg_completion_time", 30.0),)
    assert isinstance(patroller.goodness, E.If)
    spares = [a.name for a in parse_model("model x agents spare[1..3] : T").agents]
    assert spares == ["spare1", "spare2", "spare3"]
    laptop = [a for a in m.agents if a.name == "laptop1"][0]
    assert laptop.type is None and dict(laptop.possesses)["area_division"] == 1.0
    p1 = [a for a in m.agents if a.name == "patroller1"][0]
    assert m.agent_possesses(p1)["movement"] == 1.0 and m.agent_has(p1) == {"fatigue": 0.0}


def test_cms_fragment_semantics() -> None:
    m = parse_model(CMS)
    review = m.goal("ReviewPaper")
    assert review.param("type") is not None
    assert review.param("type").domain == ("poster", "short", "full")  # type: ignore[union-attr]
    assert review.param("paper").domain is None  # type: ignore[union-attr]
    table = m.table_index["paper_workload"]
    assert table.lookup("full") == 40.0 and table.lookup("huge") is None
    body = m.pmf_index["workload_pmf"].body
    assert isinstance(body, E.Binary) and body.op == "+"
    assert isinstance(body.left, E.Sum) and isinstance(body.left.body, E.Default)
    good = m.role_index["Reviewer"].goodness
    assert isinstance(good, E.Let) and [n for n, _ in good.bindings] == ["total", "max_load"]
    assert len([a for a in m.agents if a.type == "GraduateStudent"]) == 18


def test_comments_and_positions() -> None:
    m = parse_model("/* a\n block */ model x // line\n goal  Root\n")
    assert m.name == "x"
    assert (m.goals[0].span.line, m.goals[0].span.col) == (3, 2)


@pytest.mark.parametrize("text,fragment", [
    ("goal A", "expected 'model'"),
    ("model x\ngoal A(", "expected"),
    ("model x\ntrigger e : A => B", "unexpected"),
    ('model x\ntitle "open', "unterminated string"),
])
def test_syntax_errors_in_words(text: str, fragment: str) -> None:
    with pytest.raises(ParseFailure) as info:
        parse_model(text)
    assert fragment in info.value.message
    assert "NAME" not in info.value.message and "__ANON" not in info.value.message
    assert info.value.span.line >= 1


def test_syntax_error_position() -> None:
    with pytest.raises(ParseFailure) as info:
        parse_model("model x\ngoal A and {\n  goal B\n  trigger\n}\n")
    assert info.value.span.line == 4
    assert "'trigger'" in info.value.message and "'}'" in info.value.message


def test_bad_bytes_are_one_diagnostic() -> None:
    for data, code in [(b"", "empty"), (b"  \n// c\n", "empty"), (b"\xff\xfe m\x00", "encoding"),
                       (b"model x\n\x00\x01", "encoding"), (b"model \xe9", "encoding"),
                       (b"\x89PNG\r\n\x1a\n", "encoding")]:
        result = lint_bytes(data, "f.gmods")
        assert [d.code for d in result.diagnostics] == [code], data


def test_utf8_bom_accepted() -> None:
    assert lint_bytes(b"\xef\xbb\xbfmodel x\ngoal A\n", "f").diagnostics == []


def test_deep_nesting_is_a_diagnostic() -> None:
    d = 100_000
    deep_expr = ("model deep\ngoal Root\ncapability w\nrole R { achieves Root requires w "
                 "goodness = " + "(1 + " * d + "1" + ")" * d + " }\n")
    assert [x.code for x in lint_text(deep_expr).diagnostics] == ["nesting"]
    deep_goals = "model deep\n" + "goal G and {\n" * d + "goal Leaf\n" + "}\n" * d
    assert [x.code for x in lint_text(deep_goals).diagnostics] == ["nesting"]
    parens = ("model deep\ngoal Root\ncapability w\nrole R { achieves Root requires w "
              "goodness = " + "(" * d + "1" + ")" * d + " }\n")
    assert lint_text(parens).diagnostics == []
