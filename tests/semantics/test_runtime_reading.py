"""The GMoDS 2.1.02 reading (issue 25): every D row of docs/compatibility.md is one switch
of the reading, and each switch is what makes its block of
examples/compatibility/runtime-2.1.02.trace pass - turning it off fails that block (a
recorded reference of the runtime's behaviour, run without the runtime)."""

from __future__ import annotations

import dataclasses
import re
from typing import Any

import pytest

from gmodsctl.model import Model, Trigger
from gmodsctl.parse import parse_model_file
from gmodsctl.runtime.engine import Engine
from gmodsctl.runtime.static import read_model
from gmodsctl.semantics.readings import CORRECTED, GMODS_2_1_02, Semantics
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import resolve_model_path, run_trace
from tests.conftest import ROOT

TRACE = ROOT / "examples" / "compatibility" / "runtime-2.1.02.trace"

ROWS = {"D1": "keep_subtree_live", "D2": "modify_final", "D3": "whole_set_removal",
        "D4": "precedes_on_settle", "D5": "preceded_start_triggered",
        "D6": "and_waits_all", "D7": "global_removal", "D8": "descendant_raises",
        "D10": "negative_as_positive"}


def blocks() -> dict[str, range]:
    """Each `// Dn:` comment's block: its line up to the next comment."""
    lines = TRACE.read_text(encoding="utf-8").splitlines()
    starts = [(i + 1, m.group(1)) for i, line in enumerate(lines)
              if (m := re.match(r"// (D\d+):", line))]
    ends = [s for s, _ in starts[1:]] + [len(lines) + 1]
    return {row: range(s, e) for (s, row), e in zip(starts, ends, strict=True)}


def failing_lines(sem: Semantics) -> set[int]:
    trace = parse_trace(TRACE.read_text(encoding="utf-8"), str(TRACE))
    model = parse_model_file(resolve_model_path(trace))
    rep = run_trace(trace, model, sem, keep_going=True)
    return {s.line for s in rep.steps if not s.ok}


def test_the_reading_passes_every_block() -> None:
    assert failing_lines(GMODS_2_1_02) == set()
    assert set(ROWS) <= set(blocks())


@pytest.mark.parametrize("row", sorted(ROWS, key=lambda r: int(r[1:])))
def test_each_row_is_its_own_switch(row: str) -> None:
    changes: dict[str, Any] = {ROWS[row]: False}
    off = dataclasses.replace(GMODS_2_1_02, **changes)
    bad = failing_lines(off)
    assert bad & set(blocks()[row]), f"{row} off: failures at lines {sorted(bad)}"


def test_the_corrected_reading_differs_in_every_block() -> None:
    bad = failing_lines(CORRECTED)
    for row, lines in blocks().items():
        if row != "D9":                 # D9 is a note, not a different answer
            assert bad & set(lines), row


def model() -> Model:
    return parse_model_file(ROOT / "examples" / "compatibility" / "runtime.gmods")


def test_d9_is_noted_and_d8_names_the_source() -> None:
    e = Engine(model(), GMODS_2_1_02, reorganize=None)
    e.start({"site": "s"})
    res = e.event("note", {"area": "n"}, "Root[1]")
    assert any("D9" in m for m in res.messages)
    plain = Engine(model(), CORRECTED, reorganize=None)
    plain.start({"site": "s"})
    assert not any("D9" in m for m in plain.event("note", {"area": "n"}, "Root[1]").messages)
    e.event("open", {"area": "a"}, "Control[1]")
    res = e.event("redo", {"area": "x"}, "Survey[1]")
    assert any("Area[1]" in m and "D8" in m for m in res.messages)


def test_d10_reads_the_model_once_for_engine_and_verifier() -> None:
    m = model()
    read = read_model(m, GMODS_2_1_02)
    shift = [t for t in read.triggers if t.event == "shift"]
    assert [t.positive for t in shift] == [True]          # the duplicate is dropped
    assert read_model(m, CORRECTED) is m
    assert read_model(read, GMODS_2_1_02) is read
    assert Engine(m, GMODS_2_1_02, reorganize=None).model is read
    # a negative trigger to another target becomes a creation of that target
    other = dataclasses.replace(m, triggers=(*m.triggers, Trigger(
        "shift", ("area",), "Control", "Area", positive=False)))
    flipped = [t for t in read_model(other, GMODS_2_1_02).triggers
               if t.event == "shift" and t.target == "Area"]
    assert [t.positive for t in flipped] == [True]


def test_window_proofs_decline_under_the_reading() -> None:
    from gmodsctl.parse import parse_model
    from verifier.props import PropVerdict, check_property

    text = (ROOT / "examples" / "compatibility" / "runtime.gmods").read_text()
    m = parse_model(text + "\nproperty P : always forall r in Report: "
                    "r is active => parent(r) is active\n")
    prop = m.properties[0]
    r = check_property(m, GMODS_2_1_02, prop, depth=4, budget_s=5)
    assert r.verdict is not PropVerdict.PROVED
    assert any("window relations" in n for n in r.notes), r.notes
