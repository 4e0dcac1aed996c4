"""brute-force-omacs over count states returns exactly what enumerating every
combination returns (Eq. 4.29 depends only on each agent's numbers of tasks and relays),
under both readings of Φ; the default reading counts what agents already hold."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.allocate import allocate
from gmodsctl.allocate.brute import OmacsObjective, _brute
from gmodsctl.runtime import Refused
from tests.allocate.test_algorithms import retrieval_engine

AGENTS = ["capable1", "capable2", "average1", "average2", "robot1", "robot2"]


@pytest.mark.parametrize("batch", [False, True])
@given(st.lists(st.integers(1, 10), min_size=0, max_size=5), st.integers(0, 3),
       st.sets(st.sampled_from(AGENTS), min_size=1), st.booleans(),
       st.lists(st.sampled_from(AGENTS), max_size=3), st.integers(0, 100))
@settings(max_examples=30, deadline=None)
def test_count_states_equal_enumeration(batch: bool, distances: list[int], relays: int,
                                        keep: set[str], unable: bool, held: list[str],
                                        seed: int) -> None:
    runs = []
    for by_counts in (True, False):
        e = retrieval_engine(distances, relays)
        if unable:  # one agent cannot relay: options differ between goals
            e.org.agents[sorted(keep)[0]].possesses["relay"] = 0.0
        todo = [g for g in e.unassigned_leaves() if not g.startswith("Initialize")]
        for agent, goal in zip(held, todo, strict=False):   # what agents already hold
            try:
                e.assign(agent, goal)
            except Refused:
                pass
        p = e.problem(todo[len(held):])
        p.agents[:] = [a for a in p.agents if a in keep]
        runs.append((_brute(p, random.Random(seed), "omacs", by_counts=by_counts,
                            batch=batch),
                     p.notes[-1].split(" over ")[0] if p.notes else ""))
    assert runs[0] == runs[1]


@given(st.lists(st.integers(1, 10), min_size=1, max_size=4), st.integers(0, 3),
       st.integers(0, 100))
@settings(max_examples=15, deadline=None)
def test_count_states_as_rows_equal_packed(distances: list[int], relays: int,
                                           seed: int) -> None:
    """The unpacked layers (rows of counts, for teams whose mixed radix would not fit in
    one integer) give what the packed ones give."""
    import gmodsctl.allocate.brute as B

    runs = []
    for limit in (B.PACK_LIMIT, 0.0):
        e = retrieval_engine(distances, relays)
        p = e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
        old, B.PACK_LIMIT = B.PACK_LIMIT, limit
        try:
            props = _brute(p, random.Random(seed), "omacs")
        finally:
            B.PACK_LIMIT = old
        runs.append(([(x.agent, x.role, x.goal) for x in props], p.notes[-1]))
    assert runs[0] == runs[1]


def test_value_depends_only_on_counts() -> None:
    e = retrieval_engine([3, 7], 1)
    p = e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
    obj = OmacsObjective(p, p.goals)
    a = [("robot1", "Retriever"), ("capable1", "Retriever"), ("robot1", "Relayer")]
    b = [("capable1", "Retriever"), ("robot1", "Retriever"), ("robot1", "Relayer")]
    c = [("robot1", "Retriever"), ("robot1", "Retriever"), ("capable1", "Relayer")]
    assert abs(obj(a) - obj(b)) < 1e-12
    assert abs(obj(a) - obj(c)) > 1e-3


def test_the_default_reading_sees_what_agents_hold() -> None:
    """capable1 already holds four retrievals: counted (Φ = current + new), the new one
    goes elsewhere; read as the batch alone, capable1 (the best rcf) takes it."""
    e = retrieval_engine([5, 5, 5, 5, 5], 0)
    todo = [g for g in e.unassigned_leaves() if not g.startswith("Initialize")]
    for g in todo[:4]:
        e.assign("capable1", g)
    whole = allocate("brute-force-omacs", e.problem(todo[4:]), 0)
    batch = allocate("brute-force-omacs-batch", e.problem(todo[4:]), 0)
    assert whole[0].agent != "capable1"
    assert batch[0].agent in ("capable1", "capable2")
