"""The CMS experiment's vectorised choices against the allocation algorithms of
`allocate/` (issue 11): on the same papers, each paper should get reviewers of the same
kinds (review ability, stress, incentive) from both; agents of one kind are
interchangeable, so the two may break ties differently and still agree.

They do NOT agree yet, from the first paper on (found by this test, session 5):
- greedy: the experiment divides the model's rcf (Eq. 4.19, the OMACS goodness, as
  docs/experiments.md says) by n + 1, while `allocate --algorithm greedy` divides the
  role's CzM goodness - two readings of Eq. 4.21;
- attributes-greedy and attributes-enhanced: at low load reviewers of different kinds
  share goodness 1.0, and the experiment breaks those ties by its run's random order,
  `allocate` by its seeded agent order; both pick a highest-goodness reviewer, but then
  the loads differ by more than a swap of interchangeable agents.
The test is a strict xfail: it fails the day the two agree, so the marker goes then; a
tie-free instance would bind the attributes algorithms (not built)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from gmodsctl.allocate import allocate
from gmodsctl.experiments.cms import Setup, run_chunk
from gmodsctl.runtime import Engine


def _kind(m: Any, name: str) -> tuple[float, ...]:
    a = next(x for x in m.agents if x.name == name)
    pos, has = m.agent_possesses(a), m.agent_has(a)
    return (pos.get("review", 0.0), has.get("stress", 0.0), has.get("incentive", 0.0))


@pytest.mark.xfail(strict=True, reason="the experiment's vectorised choices and allocate/ "
                   "differ (module docstring)")
@pytest.mark.parametrize("algorithm", ["greedy", "attributes-greedy", "attributes-enhanced"])
def test_experiment_chooses_as_allocate_does(algorithm: str) -> None:
    setup = Setup.load("4.4.4")
    m = setup.model
    papers = 45
    detail: dict[str, Any] = {}
    run_chunk("4.4.4", papers, algorithm, 1, 11, setup, detail)
    kinds = np.asarray(detail["kinds"])[0]
    chosen = np.asarray(detail["reviewers"])[0]
    vector = [sorted(_kind(m, setup.names[int(j)]) for j in chosen[i]) for i in range(papers)]

    e = Engine(m, reorganize=None)
    e.start({})
    e.achieve("CollectPapers[1]")
    e.achieve("PartitionPapers[1]")
    goals = []
    for i in range(papers):
        for _ in range(3):
            res = e.event("review", {"paper": f"p{i}", "type": str(kinds[i])},
                          "DistributePapers[1]")
            goals.append(res.created[0])
    p = e.problem(goals, policy="distinct-by:paper")
    p.agents = [a for a in p.agents if a in setup.names]
    props = {x.goal: x.agent for x in allocate(algorithm, p, 0)}
    scalar = [sorted(_kind(m, props[g]) for g in goals[3 * i:3 * i + 3])
              for i in range(papers)]
    assert scalar == vector
