"""The bounded search's reductions and its parallel passes change no verdict: symmetry of
interchangeable specs and keys, and passes on several processes (issue 13, item 9)."""

from __future__ import annotations

import pytest

from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import CORRECTED, MUTANTS, Semantics
from tests.conftest import ROOT
from verifier import bmc as B
from verifier.bmc import Bmc, interchangeable, key_classes
from verifier.z3api import Prover

RECON = parse_model_file(ROOT / "specs/recon.gmods")
FIG = parse_model_file(ROOT / "examples/errata/fig525.gmods")
VISIBLE = [s for s in MUTANTS.values() if s.visible]


def test_interchangeable_specs_are_untriggered_leaf_siblings_with_equal_params() -> None:
    lab = interchangeable(RECON)
    assert {k for k, v in lab.items() if k != v} == {"BetaForm", "GammaForm", "BetaMove",
                                                     "GammaMove"}
    assert lab["BetaForm"] == lab["GammaForm"] == "AlphaForm"
    assert lab["GammaMove"] == "AlphaMove"
    # LeadForm raises `formed`; LeadMove's level has no domain (the others' have one)
    assert lab["LeadForm"] == "LeadForm" and lab["LeadMove"] == "LeadMove"
    m = parse_model("""model m
goal R and { goal A(k) goal B(k) goal C(k in {"x"}) goal D(j) goal E(k) }
trigger t(k) : A -> E
""")
    lab = interchangeable(m)
    assert lab["B"] == "B" and lab["C"] == "C" and lab["D"] == "D" and lab["E"] == "E"


def test_interchangeable_keys_appear_together_everywhere() -> None:
    assert key_classes(RECON) == {"formation": "formation", "level": "level",
                                  "location": "location", "points": "formation"}
    m = parse_model("""model m
goal R(a, b, c) and { goal X(a, b) goal Y(a, b, c) }
trigger t(a) : X -> Y
""")
    assert key_classes(m) == {"a": "a", "b": "b", "c": "c"}


def shortest(model: object, sem: Semantics, symmetry: bool = True
             ) -> tuple[int, str, int] | None:
    r = Bmc(model, sem, Prover(), depth=4, instances=2, budget_s=120,  # type: ignore[arg-type]
            symmetry=symmetry).run()
    cx = r.counterexample
    return (len(cx.steps), cx.constraint, r.complete_depth) if cx else None


@pytest.mark.parametrize("sem", VISIBLE, ids=[s.name for s in VISIBLE])
def test_symmetry_changes_no_counterexample(sem: Semantics) -> None:
    """Every visible seeded bug: the same shortest counterexample (length, constraint)
    with and without the symmetry reduction, on recon (which has both kinds)."""
    assert shortest(RECON, sem) == shortest(RECON, sem, symmetry=False)
    assert shortest(RECON, sem) is not None


def test_symmetry_shrinks_the_search_and_still_proves_recon() -> None:
    on = Bmc(RECON, CORRECTED, Prover(), depth=4, instances=2, budget_s=120).run()
    off = Bmc(RECON, CORRECTED, Prover(), depth=4, instances=2, budget_s=120,
              symmetry=False).run()
    assert on.counterexample is None and off.counterexample is None
    assert on.complete_depth == off.complete_depth == 4
    assert on.shapes < off.shapes * 0.7, (on.shapes, off.shapes)


@pytest.mark.parametrize("sem", [CORRECTED, MUTANTS["flat"]], ids=["corrected", "flat"])
def test_two_workers_give_what_one_gives(sem: Semantics, monkeypatch: pytest.MonkeyPatch
                                         ) -> None:
    """Passes on two processes from depth 2 on: the same counts, depth and
    counterexample (its text too) as one process."""
    monkeypatch.setattr(B, "PARALLEL_FROM", 1)
    reports = [Bmc(RECON, sem, Prover(), depth=3, instances=2, budget_s=120,
                   workers=w).run() for w in (1, 2)]
    a, b = reports
    assert (a.shapes, a.complete_depth, a.timed_out) == (b.shapes, b.complete_depth,
                                                         b.timed_out)
    if a.counterexample is None:
        assert b.counterexample is None and sem is CORRECTED
    else:
        assert b.counterexample is not None
        path = str(ROOT / "specs/recon.gmods")
        assert a.counterexample.trace_text(path, 3) == b.counterexample.trace_text(path, 3)


@pytest.mark.parametrize("cap", [1_000, 3_000, 8_000])
def test_the_trace_budget_is_the_same_on_any_number_of_workers(
        cap: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """Budgets at which a pass runs out inside a depth (1,000 and 8,000) and one at which
    the budget is spent between depths (3,000): completeness is the same on 1 and 2
    workers (issue 28: 2 workers claimed the stopped depth complete)."""
    monkeypatch.setattr(B, "PARALLEL_FROM", 1)
    runs = [Bmc(RECON, CORRECTED, Prover(), depth=6, instances=2, budget_s=120,
                max_traces=cap, workers=w).run() for w in (1, 2)]
    assert runs[0].timed_out and runs[1].timed_out
    assert (runs[0].shapes, runs[0].complete_depth) == (runs[1].shapes, runs[1].complete_depth)
    assert runs[0].complete_depth < 6
