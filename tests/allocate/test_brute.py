"""brute-force-omacs over count states returns exactly what enumerating every
combination returns (Eq. 4.29 depends only on each agent's numbers of tasks and relays)."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.allocate.brute import OmacsObjective, _brute
from tests.allocate.test_algorithms import retrieval_engine

AGENTS = ["capable1", "capable2", "average1", "average2", "robot1", "robot2"]


@given(st.lists(st.integers(1, 10), min_size=0, max_size=4), st.integers(0, 3),
       st.sets(st.sampled_from(AGENTS), min_size=1), st.booleans(), st.integers(0, 100))
@settings(max_examples=40, deadline=None)
def test_count_states_equal_enumeration(distances: list[int], relays: int, keep: set[str],
                                        unable: bool, seed: int) -> None:
    runs = []
    for by_counts in (True, False):
        e = retrieval_engine(distances, relays)
        if unable:  # one agent cannot relay: options differ between goals
            e.org.agents[sorted(keep)[0]].possesses["relay"] = 0.0
        p = e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
        p.agents[:] = [a for a in p.agents if a in keep]
        runs.append((_brute(p, random.Random(seed), "omacs", by_counts=by_counts),
                     p.notes[-1].split(" over ")[0] if p.notes else ""))
    assert runs[0] == runs[1]


def test_value_depends_only_on_counts() -> None:
    e = retrieval_engine([3, 7], 1)
    p = e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])
    goals = p.goals
    obj = OmacsObjective(p, goals)
    a = [("robot1", "Retriever"), ("capable1", "Retriever"), ("robot1", "Relayer")]
    b = [("capable1", "Retriever"), ("robot1", "Retriever"), ("robot1", "Relayer")]
    c = [("robot1", "Retriever"), ("robot1", "Retriever"), ("capable1", "Relayer")]
    assert abs(obj(a) - obj(b)) < 1e-12
    assert abs(obj(a) - obj(c)) > 1e-3
