"""The verifier is tested like a verifier: every seeded bug the constraints can see is
caught by the induction *and* by bounded model checking, and each counterexample replays
under `run` to the same violation; invisible bugs are named; the corrected semantics is
proved; C5.1 model bugs give counterexamples downstream."""

from __future__ import annotations

import pytest
import z3

from gmodsctl.parse import parse_model_file
from gmodsctl.semantics.readings import CORRECTED, MUTANTS, Semantics
from gmodsctl.trace.parse import parse_trace
from gmodsctl.trace.run import run_trace
from tests.conftest import ROOT
from verifier.bmc import Bmc
from verifier.induction import Induction, Obligation
from verifier.z3api import Prover, Verdict

FIG = parse_model_file(ROOT / "examples/errata/fig525.gmods")
VISIBLE = [s for s in MUTANTS.values() if s.visible]
INVISIBLE = [s for s in MUTANTS.values() if not s.visible]


def induction_failures(model: object, sem: Semantics) -> list[Obligation]:
    rep = Induction(model, sem, Prover()).run()  # type: ignore[arg-type]
    return [o for o in rep.obligations if o.verdict is not Verdict.PROVED]


def test_at_least_eight_visible_seeded_bugs() -> None:
    assert len(VISIBLE) >= 8
    assert {"literal", "flat", "no-propagation", "children-only",
            "overwrite-trigger-keys", "no-mod-record", "modify-adds-keys",
            "fresh-on-create"} <= {s.name for s in VISIBLE}


def test_corrected_is_proved_on_every_spec() -> None:
    for path in sorted((ROOT / "specs").glob("*.gmods")) + [ROOT / "examples/errata/fig525.gmods"]:
        assert induction_failures(parse_model_file(path), CORRECTED) == [], path


@pytest.mark.parametrize("sem", VISIBLE, ids=[s.name for s in VISIBLE])
def test_seeded_bug_caught_by_induction_and_bmc(sem: Semantics) -> None:
    assert induction_failures(FIG, sem), "the induction missed it"
    bmc = Bmc(FIG, sem, Prover(), depth=4, instances=2, budget_s=60).run()
    cx = bmc.counterexample
    assert cx is not None, "bounded model checking missed it"
    text = cx.trace_text(str(ROOT / "examples/errata/fig525.gmods"), 4)
    assert text.splitlines()[-1] == "expect constraints hold"
    assert f"semantics {sem.name}" in text
    report = run_trace(parse_trace(text, "cx.trace"), FIG, sem)
    found = report.first_violation
    assert found is not None, [s.error for s in report.steps]
    _, v = found
    assert (v.constraint, v.instance, v.key) == (cx.constraint, cx.instance, cx.key)
    # and the same trace is harmless under the corrected semantics
    assert run_trace(parse_trace(text, "cx.trace"), FIG, CORRECTED).first_violation is None


@pytest.mark.parametrize("sem", INVISIBLE, ids=[s.name for s in INVISIBLE])
def test_invisible_bugs_are_invisible_to_the_constraints(sem: Semantics) -> None:
    """docs/verifier.md lists these with what would catch them: the bounded search finds
    no violation of C5.2-C5.5 (init-overwritten is caught by the `init` lemma)."""
    bmc = Bmc(FIG, sem, Prover(), depth=3, instances=1, budget_s=60).run()
    assert bmc.counterexample is None
    checks = {o.check for o in induction_failures(FIG, sem)}
    assert checks <= {"init", "source"}


@pytest.mark.parametrize("name,constraints", [
    ("C5.1--trigger-lacks-key", {"C5.3"}),
    ("C5.1--untriggered-key", {"C5.3"}),
])
def test_c51_model_bugs_give_counterexamples_downstream(name: str, constraints: set[str]) -> None:
    m = parse_model_file(ROOT / f"tests/models/invalid/{name}.gmods")
    fails = {o.check for o in induction_failures(m, CORRECTED)}
    assert constraints <= fails
    cx = Bmc(m, CORRECTED, Prover(), depth=3, budget_s=60).run().counterexample
    assert cx is not None and cx.constraint in constraints
    report = run_trace(parse_trace(cx.trace_text("x.gmods", 3), "cx.trace"), m, CORRECTED)
    assert report.first_violation is not None


@pytest.mark.parametrize("name", ["C5.1-literal", "trigger-key-ignored", "event-keys"])
def test_relaxed_c51_models_are_proved_and_no_bounded_search_breaks_them(name: str) -> None:
    """The relaxed C5.1 (a goal may lack its parent's keys; a trigger may carry keys its
    target ignores; one event with several key sets) is sound: the induction proves
    C5.2-C5.5 and the bounded search finds no counterexample (with ``--bmc always``)."""
    m = parse_model_file(ROOT / f"tests/models/invalid/{name}.gmods")
    assert induction_failures(m, CORRECTED) == []
    bmc = Bmc(m, CORRECTED, Prover(), depth=4, budget_s=60).run()
    assert bmc.counterexample is None


def test_vacuous_hypotheses_are_a_failure() -> None:
    import z3  # the test may import z3 to build a contradiction

    p = Prover()
    x = z3.Bool("x")
    out = p.prove([x, z3.Not(x)], z3.BoolVal(False))
    assert out.verdict is Verdict.VACUOUS


def test_unknown_is_never_proved(monkeypatch: pytest.MonkeyPatch) -> None:
    """A solver that answers unknown (a timeout) yields unknown constraints and exit 3,
    never 'proved'."""
    from click.testing import CliRunner

    from gmodsctl.cli import cli
    from verifier.z3api import Outcome

    monkeypatch.setattr(Prover, "prove", lambda self, h, g, check_vacuity=True:
                        Outcome(Verdict.UNKNOWN, None, 0.0, "timeout"))
    monkeypatch.setattr(Prover, "satisfiable", lambda self, *fs:
                        Outcome(Verdict.UNKNOWN, None, 0.0, "timeout"))
    # the property proofs (declared values, state windows) ask z3 directly
    monkeypatch.setattr(z3.Solver, "check", lambda self, *a: z3.unknown)
    result = CliRunner().invoke(cli, ["verify", "--bmc-budget", "2", "--depth", "2",
                                      str(ROOT / "specs/search.gmods")])
    assert result.exit_code == 3, result.output
    lines = [ln for ln in result.output.splitlines() if ln.strip().startswith(("PROVED",
                                                                                "UNKNOWN"))]
    # only C5.1 (set computation) and rcf roles (by construction) need no solver
    proved = [ln.split()[1] for ln in lines if ln.strip().startswith("PROVED")]
    assert set(proved) <= {"C5.1", "CzM"}, lines
    assert any("UNKNOWN   C5.3" in ln for ln in lines)


@pytest.mark.parametrize("sem", VISIBLE, ids=[s.name for s in VISIBLE])
def test_the_local_cache_changes_no_counterexample(sem: Semantics,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Skipping instances whose local state already held must not hide a violation: the
    shortest counterexample is the same with the cache and with every lookup a miss."""
    def found(model: object) -> tuple[int, str] | None:
        cx = Bmc(model, sem, Prover(), depth=4, instances=2,  # type: ignore[arg-type]
                 budget_s=60).run().counterexample
        return (len(cx.steps), cx.constraint) if cx else None

    for model in (FIG, parse_model_file(ROOT / "specs/recon.gmods")):
        cached = found(model)
        with monkeypatch.context() as mp:
            mp.setattr(Bmc, "_local", lambda self, g: object())
            assert found(model) == cached


def test_propagation_as_mod_makes_the_constraints_vacuous() -> None:
    """docs/errata.md, `mod(g)` and propagation: read the proof's recursive modify(g', p')
    as recording each propagated value in the descendant's mod(g), and C5.3-C5.5 hold
    whatever arrives - a seeded bug that overwrites trigger-supplied keys, caught under
    the corrected reading, is then PROVED by the induction and unseen by BMC."""
    from dataclasses import replace

    reading = MUTANTS["propagation-as-mod"]
    assert induction_failures(FIG, reading) == []  # correct propagation: proved, as it is
    bug = MUTANTS["overwrite-trigger-keys"]
    assert induction_failures(FIG, bug) != []
    hidden = replace(bug, name="overwrite-trigger-keys+propagation-as-mod",
                     mod_on_propagation=True)
    assert induction_failures(FIG, hidden) == []
    assert Bmc(FIG, bug, Prover(), depth=3).run().counterexample is not None
    assert Bmc(FIG, hidden, Prover(), depth=3).run().counterexample is None


def test_every_expected_obligation_is_discharged_on_every_spec() -> None:
    from verifier.induction import expected_obligations
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model_file(path)
        rep = Induction(m, CORRECTED, Prover()).run()
        assert rep.coverage == "", (path, rep.coverage)
        assert rep.count == sum(expected_obligations(m).values()) > 0


@pytest.mark.parametrize("left_out", ["modify-parent", "modify-ancestor", "create by parent",
                                      "create by trigger make"])
def test_seeded_induction_that_skips_an_operation_is_not_proved(
        left_out: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """The seeded bug (issue 28): one operation kind left out of the obligations. The
    report must say so and nothing may be reported proved."""
    from verifier.run import Options, verify_model
    real = Induction.edge

    def fewer(self: Induction, parent: str | None, spec: str) -> list[Obligation]:
        return [o for o in real(self, parent, spec) if o.operation != left_out]

    monkeypatch.setattr(Induction, "edge", fewer)
    rep = verify_model(FIG, str(ROOT / "examples/errata/fig525.gmods"), CORRECTED,
                       Options(bmc="never", czm=False))
    assert "internal error" in rep.induction.coverage and left_out in rep.induction.coverage
    assert all(s.verdict is not Verdict.PROVED for s in rep.summaries
               if s.constraint != "C5.1")
    assert any(left_out in n for n in rep.notes)
