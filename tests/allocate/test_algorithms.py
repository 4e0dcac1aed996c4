"""Every algorithm returns only valid assignments; `exact` equals brute force on small
instances; the attributes algorithms beat random on expected review quality; allocation
is deterministic for a seed."""

from __future__ import annotations

import random
import statistics

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.allocate import ALGORITHMS, allocate
from gmodsctl.allocate.brute import czm_objective
from gmodsctl.parse import parse_model_file
from gmodsctl.runtime import Engine
from tests.conftest import ROOT

CMS = parse_model_file(ROOT / "specs/cms.gmods")
RETRIEVAL = parse_model_file(ROOT / "specs/retrieval.gmods")


def cms_engine(papers: list[str], reviewers: int | None = None) -> Engine:
    e = Engine(CMS, reorganize=None)
    if reviewers is not None:
        keep = {a.name for a in CMS.agents[: 2]} | {a for a in
                                                   [x.name for x in CMS.agents][2: 2 + reviewers]}
        for name in list(e.org.agents):
            if name not in keep:
                del e.org.agents[name]
    e.start({})
    e.achieve("CollectPapers[1]")
    e.achieve("PartitionPapers[1]")
    for i, kind in enumerate(papers):
        for _ in range(3):
            e.event("review", {"paper": f"p{i}", "type": kind}, "DistributePapers[1]")
    return e


def retrieval_engine(distances: list[int], relays: int) -> Engine:
    e = Engine(RETRIEVAL, reorganize=None)
    e.start({})
    for i, d in enumerate(distances):
        e.event("retrieve", {"task": f"r{i}", "distance": str(d)}, "Initialize[1]")
    for i in range(relays):
        e.event("relay", {"task": f"l{i}"}, "Initialize[1]")
    return e


def leaves(e: Engine, spec: str) -> list[str]:
    return [g for g in e.unassigned_leaves() if g.startswith(spec)]


CHEAP = [a for a in ALGORITHMS if not a.startswith("brute") and a != "exact"]


@pytest.mark.parametrize("algorithm", CHEAP)
@given(st.lists(st.sampled_from(["poster", "short", "full"]), min_size=1, max_size=6),
       st.integers(0, 1000))
@settings(max_examples=15)
def test_only_valid_assignments(algorithm: str, papers: list[str], seed: int) -> None:
    e = cms_engine(papers, reviewers=6)
    p = e.problem(leaves(e, "ReviewPaper"), policy="distinct-by:paper")
    goals = set(p.goals)
    props = allocate(algorithm, p, seed)
    assert len({x.goal for x in props}) == len(props)         # each goal at most once
    for x in props:
        assert x.goal in goals and x.goodness > 0
        assert e.instances[x.goal].state.value == "active"
    held: dict[str, set[str]] = {}
    for x in props:                                           # the policy held
        paper = e.instances[x.goal].values["paper"]
        assert paper not in held.setdefault(x.agent, set())
        held[x.agent].add(paper)


@given(st.lists(st.integers(1, 10), min_size=1, max_size=3), st.integers(0, 2),
       st.integers(0, 100))
@settings(max_examples=10, deadline=None)
def test_exact_equals_brute_force(distances: list[int], relays: int, seed: int) -> None:
    values = []
    for algorithm in ("brute-force-czm", "exact"):
        e = retrieval_engine(distances, relays)
        p = e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
        # keep brute force small: three agents
        for a in list(p.agents)[3:]:
            p.agents.remove(a)
        props = allocate(algorithm, p, seed)
        fresh = retrieval_engine(distances, relays).problem(p.goals)
        value, _ = czm_objective(fresh, [(x.agent, x.role) for x in props],
                                 [x.goal for x in props])
        values.append(value)
    assert values[0] == pytest.approx(values[1], abs=1e-9)


def review_quality(algorithm: str, seed: int) -> float:
    rng = random.Random(seed)
    papers = [rng.choice(["poster", "short", "full"]) for _ in range(14)]
    e = cms_engine(papers, reviewers=10)
    p = e.problem(leaves(e, "ReviewPaper"), policy="distinct-by:paper")
    allocate(algorithm, p, seed)
    qualities = []
    for agent, led in p.scorer.ledgers.items():
        for a in led.assignments:
            if a.goal.spec == "ReviewPaper":
                qualities.append(p.scorer.score(agent, "Reviewer", a.goal,
                                                exclude=a.goal).value)
    return statistics.mean(qualities)


def test_attributes_algorithms_beat_random_on_review_quality() -> None:
    seeds = range(12)
    rand = statistics.mean(review_quality("random", s) for s in seeds)
    for algorithm in ("attributes-greedy", "attributes-enhanced"):
        assert statistics.mean(review_quality(algorithm, s) for s in seeds) >= rand


@pytest.mark.parametrize("algorithm", CHEAP + ["exact"])
def test_same_seed_same_assignments(algorithm: str) -> None:
    runs = []
    for _ in range(2):
        e = retrieval_engine([3, 5, 7], 2)
        p = e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
        runs.append(allocate(algorithm, p, 7))
    assert runs[0] == runs[1]
