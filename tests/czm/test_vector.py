"""The vectorised evaluator agrees with the scalar one on the same AST."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.czm.goodness import goodness
from gmodsctl.czm.scalar import AssignmentView, GoalView
from gmodsctl.czm.scoring import cacheable_sums
from gmodsctl.czm.vector import VecEnv, checked, evaluate_vec
from gmodsctl.parse import parse_model_file
from tests.conftest import ROOT

CMS = parse_model_file(ROOT / "specs/cms.gmods")
ROLE = CMS.role_index["Reviewer"]
PMF = CMS.pmf_index["workload_pmf"]
KINDS = ["poster", "short", "full"]


@settings(max_examples=50)
@given(st.lists(st.tuples(st.floats(0.1, 1.0), st.floats(0, 100), st.floats(0, 100),
                          st.sampled_from(KINDS),
                          st.lists(st.sampled_from(KINDS), max_size=8)),
                min_size=1, max_size=12))
def test_reviewer_goodness_scalar_equals_vector(rows: list[tuple[float, float, float, str,
                                                                  list[str]]]) -> None:
    scalar = []
    for review, stress, incentive, kind, held in rows:
        goal = GoalView("ReviewPaper", {"paper": "p", "type": kind})
        others = [AssignmentView("Reviewer", GoalView("ReviewPaper", {"paper": f"q{i}",
                                                                      "type": k}))
                  for i, k in enumerate(held)]
        scalar.append(goodness(CMS, ROLE, {"review": review},
                               {"stress": stress, "incentive": incentive, "workload": 0.0},
                               goal, others).value)
    n = len(rows)
    (sum_node,) = list(cacheable_sums(PMF.body))
    table: dict[object, float] = {k: float(v) for k, v in
                                  CMS.table_index["paper_workload"].entries}
    base = VecEnv(CMS, n, agent={"review": np.array([r[0] for r in rows]),
                                 "stress": np.array([r[1] for r in rows]),
                                 "incentive": np.array([r[2] for r in rows])},
                  goal={"type": np.array([r[3] for r in rows], dtype=object),
                        "paper": np.array(["p"] * n, dtype=object)},
                  spec=np.array(["ReviewPaper"] * n, dtype=object),
                  sums={id(sum_node): np.array([sum(table[k] for k in r[4]) for r in rows])})
    workload = evaluate_vec(PMF.body, base)
    base.agent = {**base.agent, "workload": workload}
    vector = checked(evaluate_vec(ROLE.goodness, base))  # type: ignore[arg-type]
    assert np.allclose(vector, scalar)
