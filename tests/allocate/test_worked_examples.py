"""The thesis's worked examples, computed from the shipped models."""

from __future__ import annotations

import math

from gmodsctl.czm.goodness import goodness, pmf_value
from gmodsctl.czm.scalar import AssignmentView, GoalView
from gmodsctl.experiments.retrieval import simulate_task
from gmodsctl.parse import parse_model_file
from tests.conftest import ROOT

CMS = parse_model_file(ROOT / "specs/cms.gmods")


def tenured() -> tuple[dict[str, float], dict[str, float]]:
    tp = CMS.agent_type_index["TenuredProfessor"]
    return dict(tp.possesses), dict(tp.has)


def test_cms_six_short_papers() -> None:
    """§4.4.1: a tenured professor with 6 short papers has workload 120 %. Eq. 4.17 gives
    total load 120 + 0 - 30 = 90 < 100, so review quality 100 % - not the text's 66.6 %
    (an erratum: docs/errata.md)."""
    pos, has = tenured()
    role = CMS.role_index["Reviewer"]
    papers = [GoalView("ReviewPaper", {"paper": f"p{i}", "type": "short"}) for i in range(6)]
    others = [AssignmentView("Reviewer", g) for g in papers[1:]]
    workload = pmf_value(CMS, "workload_pmf", role, pos, has, papers[0], others, {})
    assert workload == 120.0
    q = goodness(CMS, role, pos, has, papers[0], others)
    assert q.value == 1.0
    # the text's 66.6 % would need total load 150 = workload + incentive (sign swapped)
    assert math.isclose(100 / (120 + 30 - 0), 0.6666, rel_tol=1e-3)


def test_cms_overload_follows_eq_4_22() -> None:
    pos, has = tenured()
    role = CMS.role_index["Reviewer"]
    papers = [GoalView("ReviewPaper", {"paper": f"p{i}", "type": "full"}) for i in range(4)]
    others = [AssignmentView("Reviewer", g) for g in papers[1:]]
    # workload 160, total 130 >= max load 100: quality 100/130
    assert math.isclose(goodness(CMS, role, pos, has, papers[0], others).value, 100 / 130)


def test_retrieval_worked_example() -> None:
    """§4.5.1: a capable human, distance 2: progress 1/2, then 1/2.06, and a final fatigue
    of 6 % after a third time unit."""
    run = simulate_task(distance=2, ability=1.0)
    assert run.steps[0] == 0.5
    assert math.isclose(run.steps[1], 1 / 2.06)
    assert run.time_units == 3
    assert math.isclose(run.fatigue, 0.06, rel_tol=1e-9)
    assert math.isclose(0.5 + 1 / 2.06, 0.985, abs_tol=1e-3)
