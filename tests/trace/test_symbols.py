"""Names in traces (for the language server): each occurrence spans its name."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from gmodsctl.trace.parse import strip_comment
from gmodsctl.trace.symbols import line_symbols, trace_symbols

ROOT = Path(__file__).resolve().parents[2]
TRACES = sorted(ROOT.glob("examples/*/*.trace"))


@pytest.mark.parametrize("path", TRACES, ids=lambda p: p.name)
def test_occurrences_span_their_names(path: Path) -> None:
    text = path.read_text()
    lines = text.split("\n")
    occs = trace_symbols(text)
    assert occs
    for o in occs:
        s = o.span
        assert lines[s.line - 1][s.col - 1:s.end_col - 1] == o.name, o
    instances = sum(len(re.findall(r"\b\w+\[\d+\]", strip_comment(x))) for x in lines)
    assert sum(o.kind == "instance" for o in occs) == instances


def test_line_kinds() -> None:
    kinds = {(o.kind, o.name) for o in line_symbols(
        1, 'event patrol(sector="n1") by DivideArea[1]  // the first')}
    assert kinds == {("event", "patrol"), ("key", "sector"), ("instance", "DivideArea[1]"),
                     ("goal", "DivideArea")}
    kinds = {(o.kind, o.name) for o in line_symbols(1, "assign robot1 to Patrol[2] as Patroller")}
    assert ("agent", "robot1") in kinds and ("role", "Patroller") in kinds
    kinds = {(o.kind, o.name) for o in line_symbols(1, "expect Patrol[2].area == \"n\"")}
    assert ("key", "area") in kinds
    kinds = {(o.kind, o.name) for o in line_symbols(1, "add agent r9 : Robot { has speed = 1 }")}
    assert {("agent", "r9"), ("agenttype", "Robot"), ("attribute", "speed")} <= kinds
    assert line_symbols(1, "// only a comment") == []
