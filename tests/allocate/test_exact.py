"""`exact` against brute force and against itself with the pool and dominance off; the
pool is exactly the agents whose scores ignore assignments; policies hold; the monotonicity
guard refuses to call a result optimal when goodness rises with load."""

from __future__ import annotations

import random
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.allocate import allocate
from gmodsctl.allocate.base import Problem
from gmodsctl.allocate.brute import czm_objective
from gmodsctl.allocate.exact import ExactStats, exact
from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine
from tests.allocate.test_algorithms import cms_engine, leaves, retrieval_engine


def retrieval_problem(distances: list[int], relays: int,
                      keep: list[str] | None = None) -> Problem:
    e = retrieval_engine(distances, relays)
    p = e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
    if keep is not None:
        p.agents[:] = [a for a in p.agents if a in keep]
    return p


def objective(p: Problem, props: list[Any]) -> float:
    value, _ = czm_objective(p, [(x.agent, x.role) for x in props], [x.goal for x in props])
    return value


def stats(p: Problem) -> ExactStats:
    s = p.exact_stats  # type: ignore[attr-defined]
    assert isinstance(s, ExactStats)
    return s


MIXED = ["capable1", "average1", "robot1", "robot2"]


@given(st.lists(st.integers(1, 10), min_size=1, max_size=3), st.integers(0, 2),
       st.integers(0, 100))
@settings(max_examples=15, deadline=None)
def test_exact_with_pool_equals_brute_force(distances: list[int], relays: int,
                                            seed: int) -> None:
    """Humans and robots: the robots are the pool (closed form), the humans searched."""
    values = []
    for algorithm in ("brute-force-czm", "exact"):
        p = retrieval_problem(distances, relays, MIXED)
        props = allocate(algorithm, p, seed)
        assert len(props) == len(distances) + relays
        values.append(objective(retrieval_problem(distances, relays, MIXED), props))
        if algorithm == "exact":
            assert stats(p).pool == 2 and stats(p).proved
    assert values[0] == pytest.approx(values[1], abs=1e-9)


@given(st.lists(st.integers(1, 10), min_size=1, max_size=7), st.integers(0, 3),
       st.integers(0, 100))
@settings(max_examples=15, deadline=None)
def test_pool_and_dominance_change_nothing(distances: list[int], relays: int,
                                           seed: int) -> None:
    """All six agents: the search with the pool equals the plain branch and bound."""
    values = []
    for use_pool in (True, False):
        p = retrieval_problem(distances, relays)
        props = exact(p, random.Random(seed), use_pool=use_pool)
        assert stats(p).pool == (2 if use_pool else 0)
        values.append(objective(retrieval_problem(distances, relays), props))
    assert values[0] == pytest.approx(values[1], abs=1e-9)


def test_target_instance_is_proved_and_beats_the_heuristics() -> None:
    """6 agents x 20 goals of the retrieval model (14 retrievals, 6 relays): solved to
    optimality (the time is in benchmarks/alloc_scale.py)."""
    rng = random.Random(0)
    distances = [rng.randint(1, 10) for _ in range(14)]
    p = retrieval_problem(distances, 6)
    assert len(p.goals) == 20 and len([a for a in p.agents if a != "environment"]) == 6
    best = objective(retrieval_problem(distances, 6), allocate("exact", p, 0))
    assert stats(p).proved and stats(p).gap == 0 and stats(p).nodes > 0
    assert "gap 0" in p.notes[-1]
    for algorithm in ("greedy", "attributes-greedy", "attributes-enhanced", "round-robin"):
        other = allocate(algorithm, retrieval_problem(distances, 6), 0)
        assert objective(retrieval_problem(distances, 6), other) <= best + 1e-9


@given(st.lists(st.sampled_from(["poster", "short", "full"]), min_size=1, max_size=2),
       st.integers(0, 100))
@settings(max_examples=8, deadline=None)
def test_exact_under_a_policy_equals_brute_force(papers: list[str], seed: int) -> None:
    """CMS with distinct reviewers per paper: no pool (a policy couples the agents)."""
    values = []
    for algorithm in ("brute-force-czm", "exact"):
        e = cms_engine(papers, reviewers=4)
        p = e.problem(leaves(e, "ReviewPaper"), policy="distinct-by:paper")
        props = allocate(algorithm, p, seed)
        held: dict[str, set[str]] = {}
        for x in props:
            paper = e.instances[x.goal].values["paper"]
            assert paper not in held.setdefault(x.agent, set())
            held[x.agent].add(paper)
        e2 = cms_engine(papers, reviewers=4)
        values.append(objective(e2.problem(leaves(e2, "ReviewPaper")), props))
    assert values[0] == pytest.approx(values[1], abs=1e-9)


def test_constant_score_finds_exactly_the_assignment_free_agents() -> None:
    p = retrieval_problem([3], 1)
    for a in ("capable1", "average2"):
        for g in p.goals:
            for r in p.roles_for(g):
                assert p.scorer.constant_score(a, r, p.views[g]) is None
    for g in p.goals:
        for r in p.roles_for(g):
            c = p.scorer.constant_score("robot1", r, p.views[g])
            assert c is not None and c == pytest.approx(p.score("robot1", r, g))


RISING = """model rising
goal Root and { goal Work(size) }
trigger work(size) : Root -> Work
capability work
attribute load : quantity lower
pmf load_pmf moderates load = sum(a in assignments: 1) + 1
role Worker { achieves Work requires work needs load uses load_pmf
              goodness = 1 - 1 / (agent.load + 1) }
agenttype T { possesses work = 1 has load = 0 }
agents w[1..2] : T
"""


def rising_problem() -> Problem:
    e = Engine(parse_model(RISING), reorganize=None)
    e.start({})
    for i in range(4):
        e.event("work", {"size": str(i)}, "Root[1]")
    return e.problem()


def test_goodness_rising_with_load_is_never_called_optimal_by_the_search() -> None:
    p = rising_problem()
    exact(p, random.Random(0), method="search")
    s = stats(p)
    assert not s.monotone and not s.proved and s.gap == float("inf")
    assert "not proved optimal" in p.notes[-1]


def test_the_dynamic_programme_needs_no_monotonicity() -> None:
    """Rising goodness: the programme proves the optimum, equal to brute force (all four
    goals to one worker: 4 x (1 - 1/5) = 3.2 beats 2 x 2 x (1 - 1/3) = 2.67)."""
    p = rising_problem()
    props = exact(p, random.Random(0))
    assert stats(p).proved and "dynamic programme" in p.notes[-1]
    q = rising_problem()
    brute = allocate("brute-force-czm", q, 0)
    assert objective(rising_problem(), props) == pytest.approx(3.2)
    assert objective(rising_problem(), brute) == pytest.approx(3.2)
    assert len({x.agent for x in props}) == 1


@pytest.mark.parametrize("method", ["search", "dp"])
@given(st.lists(st.integers(1, 10), min_size=1, max_size=3), st.integers(0, 2),
       st.integers(0, 100))
@settings(max_examples=12, deadline=None)
def test_each_method_equals_brute_force(method: str, distances: list[int], relays: int,
                                        seed: int) -> None:
    """Three humans (no pool): the branch and bound and the programme, each forced."""
    keep = ["capable1", "average1", "average2"]
    p = retrieval_problem(distances, relays, keep)
    value = objective(retrieval_problem(distances, relays, keep),
                      exact(p, random.Random(seed), method=method))
    assert stats(p).proved
    brute = allocate("brute-force-czm", retrieval_problem(distances, relays, keep), seed)
    assert value == pytest.approx(objective(retrieval_problem(distances, relays, keep), brute),
                                  abs=1e-9)


@given(st.lists(st.integers(1, 10), min_size=1, max_size=9), st.integers(0, 4),
       st.integers(0, 100))
@settings(max_examples=12, deadline=None)
def test_programme_equals_search_on_all_agents(distances: list[int], relays: int,
                                               seed: int) -> None:
    values = []
    for method in ("dp", "search"):
        p = retrieval_problem(distances, relays)
        values.append(objective(retrieval_problem(distances, relays),
                                exact(p, random.Random(seed), method=method)))
        assert stats(p).proved
    assert values[0] == pytest.approx(values[1], abs=1e-9)


def test_programme_refuses_a_policy() -> None:
    e = cms_engine(["short"], reviewers=4)
    p = e.problem(leaves(e, "ReviewPaper"), policy="distinct-by:paper")
    with pytest.raises(ValueError, match="does not apply"):
        exact(p, random.Random(0), method="dp")
