"""Every example trace runs green; the recon example reproduces Figs. 5.27/5.28."""

from __future__ import annotations

from pathlib import Path

import pytest

from gmodsctl.parse import parse_model_file
from gmodsctl.semantics.readings import semantics
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import resolve_model_path, run_trace
from tests.conftest import ROOT

TRACES = sorted((ROOT / "examples").rglob("*.trace"))


def run_file(path: Path):  # type: ignore[no-untyped-def]
    trace = parse_trace(path.read_text(encoding="utf-8"), str(path))
    model = parse_model_file(resolve_model_path(trace))
    return run_trace(trace, model, semantics(trace.semantics or "corrected"))


def test_examples_present() -> None:
    folders = {p.parent.name for p in TRACES}
    assert {"recon", "ied", "emergency", "precedes", "or-goals"} <= folders
    assert len(TRACES) >= 9


@pytest.mark.parametrize("path", TRACES, ids=[p.stem for p in TRACES])
def test_example_passes(path: Path) -> None:
    report = run_file(path)
    assert report.failures == [], [(s.line, s.error) for s in report.failures]
    assert any(s.kind == "expect" for s in report.steps)


def test_recon_level_change_is_fig_5_27() -> None:
    report = run_file(ROOT / "examples/recon/level-change.trace")
    modify = next(s for s in report.steps if s.kind == "modify")
    assert modify.result is not None
    assert modify.result.affected == ["LeadMove[1]", "AlphaMove[1]", "BetaMove[1]",
                                      "GammaMove[1]"]
    assert modify.result.notified == [("red", "LeadMove[1]"), ("blue", "AlphaMove[1]"),
                                      ("green", "BetaMove[1]"), ("black", "GammaMove[1]")]
    assert modify.result.inherited("LeadMove[1]", "level")
    assert not modify.result.inherited("GoTo[1]", "level")


def test_recon_reaction_table_is_fig_5_28() -> None:
    """Followers keep `spacing[level]` from their reference robot; the leader does not
    react. Computed from the run's notifications and the model's table."""
    model = parse_model_file(ROOT / "specs/recon.gmods")
    spacing = model.table_index["spacing"]
    report = run_file(ROOT / "examples/recon/level-change.trace")
    modify = next(s for s in report.steps if s.kind == "modify")
    assert modify.result is not None
    table = {}
    for agent, goal in modify.result.notified:
        inst = report.engine.instances[goal]
        follower = inst.spec != "LeadMove"
        before, after = spacing.lookup("MEDIUM"), spacing.lookup(inst.values["level"])
        table[agent] = (before, after) if follower else None
    assert table == {"red": None, "blue": (1100.0, 1000.0), "green": (1100.0, 1000.0),
                     "black": (1100.0, 1000.0)}


def test_appendix_e_marks_what_the_log_marks() -> None:
    """Appendix E: a leaf's `state` is its own modification (printed without *), its
    other keys are inherited (*); each leaf modification affects only that leaf, and the
    two Go To modifications (log lines 37 and 43) affect exactly the four Move leaves."""
    report = run_file(ROOT / "examples/recon/appendix-e.trace")
    mods = [s for s in report.steps if s.kind == "modify"]
    assert len(mods) == 12 + 2
    for s in mods[:12]:
        assert s.result is not None and len(s.result.affected) == 1
        [leaf] = s.result.affected
        assert s.result.changed == {leaf: {"state": s.op.split('"')[1]}}
        assert (leaf, "state") in s.result.explicit  # printed without *
    for s, keys in zip(mods[12:], (["level"], ["location", "points"]), strict=True):
        assert s.result is not None
        assert sorted(s.result.affected) == ["AlphaMove[1]", "BetaMove[1]", "GammaMove[1]",
                                             "LeadMove[1]"]
        changed = s.result.changed["BetaMove[1]"]
        assert "state" not in changed and set(keys) <= set(changed)  # its own state is kept
        assert all(s.result.inherited("BetaMove[1]", k) for k in keys)  # printed with *
