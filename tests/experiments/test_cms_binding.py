"""The CMS experiment's vectorised choices bound to the allocation algorithms of `allocate/`
(issue 11): on the same papers and with the same tie order, each paper gets exactly the
same three reviewers from `run_chunk` and from `allocate`.

Two things had to line up (found by this test in session 5, when it was a strict xfail):
- **Greedy's goodness.** §4.4.4 says "the goodness function for the reviewer role for the
  greedy and round robin algorithms is defined by Equation 4.19" - the OMACS rcf, not the
  CzM goodness - and the experiment divides rcf by n + 1 (Eq. 4.21). `allocate --algorithm
  greedy` divides whatever goodness the model gives the role, so the thesis's greedy is
  `allocate` on the model with the Reviewer's goodness clause removed (rcf by Eq. 3.1).
  Both readings are kept: the algorithm is generic (Fig. D.3 says "goodness"), the
  experiment follows the text.
- **Ties.** Reviewers of different kinds share goodness 1.0 at low load. The experiment
  breaks ties by each run's seeded agent order, `allocate` by its seeded agent order
  (`agent_order`); with the same order on both sides (the test hands the run's order to
  `allocate`) there is nothing left to differ.
`random` draws from different generators on the two sides and is not bound."""

from __future__ import annotations

import random
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gmodsctl.allocate import allocate, base
from gmodsctl.experiments.cms import Setup, model_path, run_chunk
from gmodsctl.model import Model
from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine

ALGORITHMS = ["round-robin", "greedy", "attributes-greedy", "attributes-enhanced"]


def rcf_model() -> Model:
    """specs/cms.gmods with the Reviewer's goodness clause removed: rcf (Eq. 3.1/4.19)."""
    text = Path(model_path()).read_text()
    stripped, n = re.subn(r"\n    goodness = let total.*?max_load / total\n", "\n", text,
                          flags=re.S)
    assert n == 1, "the Reviewer's goodness clause changed shape"
    return parse_model(stripped)


def by_allocate(m: Model, kinds: np.ndarray, algorithm: str, order: list[str],
                monkeypatch: pytest.MonkeyPatch) -> list[list[str]]:
    e = Engine(m, reorganize=None)
    e.start({})
    e.achieve("CollectPapers[1]")
    e.achieve("PartitionPapers[1]")
    goals = []
    for i, kind in enumerate(kinds):
        for _ in range(3):
            res = e.event("review", {"paper": f"p{i}", "type": str(kind)},
                          "DistributePapers[1]")
            goals.append(res.created[0])
    p = e.problem(goals, policy="distinct-by:paper")
    p.agents = [a for a in p.agents if a in order]
    monkeypatch.setattr(base, "agent_order", lambda p_, rng: list(order))
    props = {x.goal: x.agent for x in allocate(algorithm, p, 0)}
    return [sorted(props[g] for g in goals[3 * i:3 * i + 3]) for i in range(len(kinds))]


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("seed,papers", [(11, 45), (3, 70)])
def test_experiment_chooses_as_allocate_does(algorithm: str, seed: int, papers: int,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    setup = Setup.load("4.4.4")
    detail: dict[str, Any] = {}
    run_chunk("4.4.4", papers, algorithm, 1, seed, setup, detail)
    kinds = np.asarray(detail["kinds"])[0]
    rank = np.asarray(detail["order"])[0]
    order = [setup.names[int(j)] for j in np.argsort(rank)]
    chosen = np.asarray(detail["reviewers"])[0]
    vector = [sorted(setup.names[int(j)] for j in chosen[i]) for i in range(papers)]
    m = rcf_model() if algorithm == "greedy" else setup.model
    assert by_allocate(m, kinds, algorithm, order, monkeypatch) == vector


def test_the_binding_sees_a_different_reading(monkeypatch: pytest.MonkeyPatch) -> None:
    """Greedy on the CzM goodness (the model as shipped) is not the experiment's greedy:
    the comparison above can fail."""
    setup = Setup.load("4.4.4")
    detail: dict[str, Any] = {}
    run_chunk("4.4.4", 45, "greedy", 1, 11, setup, detail)
    kinds = np.asarray(detail["kinds"])[0]
    order = [setup.names[int(j)] for j in np.argsort(np.asarray(detail["order"])[0])]
    chosen = np.asarray(detail["reviewers"])[0]
    vector = [sorted(setup.names[int(j)] for j in chosen[i]) for i in range(45)]
    assert by_allocate(setup.model, kinds, "greedy", order, monkeypatch) != vector
    _ = random  # the algorithms' rng is unused once the order is fixed
