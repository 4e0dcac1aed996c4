"""`exact` by columns against brute force and the branch and bound (small and larger teams,
repeated kinds, agents that already hold work), its refusals, its monotonicity guard, and
seeded bugs in the packing that the differential comparison catches."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.allocate import allocate, exact_columns
from gmodsctl.allocate.base import Problem
from gmodsctl.allocate.exact import AUTO_SEARCH_NODES, exact
from gmodsctl.model import Model
from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine
from tests.allocate.test_exact import MIXED, objective, retrieval_problem, stats

ROOT = Path(__file__).resolve().parents[2]


def team(capable: int, average: int, robots: int) -> Model:
    """The retrieval model with another team (it takes real-valued distances)."""
    text = (ROOT / "specs/retrieval.gmods").read_text()
    assert "distance : number in [0, 100]" in text
    for kind, n in (("capable", capable), ("average", average), ("robot", robots)):
        text = text.replace(f"agents {kind}[1..2]", f"agents {kind}[1..{n}]")
    return parse_model(text)


def team_problem(m: Model, distances: list[str], relays: int,
                 held: dict[str, list[str]] | None = None) -> Problem:
    e = Engine(m, reorganize=None)
    e.start({})
    for a, ds in (held or {}).items():
        for i, d in enumerate(ds):
            res = e.event("retrieve", {"task": f"old-{a}-{i}", "distance": d}, "Initialize[1]")
            e.assign(a, res.created[0], "Retriever")
    todo = []
    for i, d in enumerate(distances):
        todo.append(e.event("retrieve", {"task": f"r{i}", "distance": d},
                            "Initialize[1]").created[0])
    for i in range(relays):
        todo.append(e.event("relay", {"task": f"l{i}"}, "Initialize[1]").created[0])
    return e.problem(todo)


@given(st.lists(st.integers(1, 10), min_size=1, max_size=3), st.integers(0, 2),
       st.integers(0, 100))
@settings(max_examples=15, deadline=None)
def test_columns_equal_brute_force(distances: list[int], relays: int, seed: int) -> None:
    p = retrieval_problem(distances, relays, MIXED)
    value = objective(retrieval_problem(distances, relays, MIXED),
                      exact(p, random.Random(seed), method="columns"))
    assert stats(p).proved and "exact (columns)" in p.notes[-1]
    brute = allocate("brute-force-czm", retrieval_problem(distances, relays, MIXED), seed)
    assert value == pytest.approx(objective(retrieval_problem(distances, relays, MIXED), brute),
                                  abs=1e-9)


@given(st.lists(st.integers(1, 10), min_size=1, max_size=10), st.integers(0, 4),
       st.integers(0, 100))
@settings(max_examples=15, deadline=None)
def test_columns_equal_search_with_repeated_kinds(distances: list[int], relays: int,
                                                  seed: int) -> None:
    """Integer distances repeat: columns are multisets of kinds with multiplicities."""
    values = []
    for method in ("columns", "search"):
        p = retrieval_problem(distances, relays)
        values.append(objective(retrieval_problem(distances, relays),
                                exact(p, random.Random(seed), method=method)))
        assert stats(p).proved
    assert values[0] == pytest.approx(values[1], abs=1e-9)


HELD = st.dictionaries(st.sampled_from(["capable1", "capable2", "average1", "average3"]),
                       st.lists(st.sampled_from(["1", "2.5", "4"]), max_size=2), max_size=3)


@given(st.lists(st.sampled_from(["1", "1.5", "2", "3", "5", "8", "9.75"]), min_size=1,
                max_size=8), st.integers(0, 3), HELD, st.integers(0, 100))
@settings(max_examples=12, deadline=None)
def test_columns_equal_search_on_a_larger_team_that_holds_work(
        distances: list[str], relays: int, held: dict[str, list[str]], seed: int) -> None:
    """Three capable, three average, two robots; some humans already hold retrievals (their
    signatures differ, so they form classes of their own)."""
    m = team(3, 3, 2)
    values = []
    for method in ("columns", "search"):
        p = team_problem(m, distances, relays, held)
        values.append(objective(team_problem(m, distances, relays, held),
                                exact(p, random.Random(seed), method=method)))
        assert stats(p).proved
    assert values[0] == pytest.approx(values[1], abs=1e-9)


def test_auto_takes_columns_where_the_search_stops_and_proves_ten_by_fifty() -> None:
    """The issue's 10 agents x 50 retrieval goals (35 retrievals at real distances, 15
    relays): the branch and bound stops at its share of nodes, columns prove the optimum
    (the time is in benchmarks/exact_scale.py)."""
    rng = random.Random(0)
    m = team(3, 3, 4)
    distances = [f"{rng.uniform(1, 10):.3f}" for _ in range(35)]
    p = team_problem(m, distances, 15)
    props = exact(p, random.Random(0))
    assert len(props) == 50
    note = p.notes[-1]
    assert note.startswith("exact (columns) (the branch and bound stopped at "
                           f"{AUTO_SEARCH_NODES:,} nodes)")
    assert stats(p).proved and stats(p).columns > 0
    best = objective(team_problem(m, distances, 15), props)
    assert best == pytest.approx(stats(p).best, abs=1e-9)
    for algorithm in ("greedy", "attributes-greedy", "attributes-enhanced"):
        other = allocate(algorithm, team_problem(m, distances, 15), 0)
        assert objective(team_problem(m, distances, 15), other) <= best + 1e-9


def test_columns_give_the_twenty_tasks_example_the_search_s_choice() -> None:
    """Among equal optima the columns' canonical form is the branch and bound's (agent
    symmetry in the seeded order, kinds in goal order)."""
    rng = random.Random(0)
    distances = [rng.randint(1, 10) for _ in range(14)]
    chosen = []
    for method in ("columns", "search"):
        p = retrieval_problem(distances, 6)
        chosen.append(sorted((x.goal, x.agent, x.role)
                             for x in exact(p, random.Random(3), method=method)))
    assert chosen[0] == chosen[1]


def test_columns_refuse_where_they_do_not_apply() -> None:
    keep = ["capable1", "average1"]   # no pool
    with pytest.raises(ValueError, match="columns does not apply"):
        exact(retrieval_problem([3, 4], 1, keep), random.Random(0), method="columns")
    p = retrieval_problem([3, 4], 1, MIXED)
    p.policy = lambda *_: True   # a policy couples the agents
    with pytest.raises(ValueError, match="columns does not apply"):
        exact(p, random.Random(0), method="columns")
    p = retrieval_problem([1, 2, 3, 4], 0, MIXED)
    p.notes.clear()
    exact(p, random.Random(0), method="auto")   # auto falls back, never raises
    assert p.notes and p.notes[-1].startswith("exact (")


RISING_WITH_POOL = """model rising
goal Root and { goal Work(size) }
trigger work(size) : Root -> Work
capability work, machine
attribute load : quantity lower
pmf load_pmf moderates load = sum(a in assignments: 1) + 1
role Worker { achieves Work requires work needs load uses load_pmf
              goodness = 1 - 1 / (agent.load + 1) }
role Machine { achieves Work requires machine goodness = 0.4 }
agenttype T { possesses work = 1 has load = 0 }
agenttype M { possesses machine = 1 }
agents w[1..2] : T
agents m[1..1] : M
"""


def test_goodness_rising_with_load_is_never_called_optimal_by_columns() -> None:
    e = Engine(parse_model(RISING_WITH_POOL), reorganize=None)
    e.start({})
    for i in range(3):
        e.event("work", {"size": str(i)}, "Root[1]")
    p = e.problem()
    exact(p, random.Random(0), method="columns")
    assert "exact (columns)" in p.notes[-1]
    assert not stats(p).monotone and not stats(p).proved
    assert "not proved optimal" in p.notes[-1]


TWO_CAPABLE = ["capable1", "capable2", "average1", "robot1"]
INSTANCES = [([10, 2, 5, 2], MIXED), ([2, 2, 6], MIXED), ([7, 1, 5, 9, 8, 7], TWO_CAPABLE),
             ([10, 9, 3, 6], TWO_CAPABLE), ([1, 2, 3, 9], MIXED)]


def _columns_agree_with_the_search() -> bool:
    """Columns against the branch and bound (itself tested against brute force above)."""
    for distances, keep in INSTANCES:
        values = [objective(retrieval_problem(distances, 1, keep),
                            exact(retrieval_problem(distances, 1, keep), random.Random(0),
                                  method=method)) for method in ("columns", "search")]
        if abs(values[0] - values[1]) > 1e-9:
            return False
    return True


def test_the_differential_comparison_catches_seeded_packing_bugs(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Each mutant makes the differential comparison fail on the fixed instances."""
    assert _columns_agree_with_the_search()
    node = exact_columns._Packing._node

    def bound_too_tight(self: exact_columns._Packing, i: int) -> tuple[float, float, object]:
        value, own, fits = node(self, i)
        return value * 0.5, own, fits
    monkeypatch.setattr(exact_columns._Packing, "_node", bound_too_tight)
    assert not _columns_agree_with_the_search()
    monkeypatch.undo()

    columns = exact_columns._columns

    def singletons_only(search: object, counts: object, limit: int) -> object:
        out = columns(search, counts, limit)  # type: ignore[arg-type]
        for c in out or []:
            keep = [j for j, s in enumerate(c.sets) if len(s) == 1]
            c.sets = [c.sets[j] for j in keep]
            c.gain, c.usage = c.gain[keep], c.usage[keep]
        return out
    monkeypatch.setattr(exact_columns, "_columns", singletons_only)
    assert not _columns_agree_with_the_search()


def test_the_packing_s_kept_fits_are_the_recomputed_ones(monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    """The columns that still fit are kept up to date as columns are taken and given back
    (issue 24); at every node they equal the capacities' recomputation."""
    real = exact_columns._Packing._node
    checked = [0]

    def node(self: exact_columns._Packing, i: int) -> object:
        for ci, c in enumerate(self.classes):
            fresh = (c.usage <= self.cap).all(axis=1)
            assert ((self.over[ci] == 0) == fresh).all()
        checked[0] += 1
        return real(self, i)

    monkeypatch.setattr(exact_columns._Packing, "_node", node)
    rng = random.Random(3)
    p = team_problem(team(3, 3, 2), [f"{rng.uniform(1, 10):.3f}" for _ in range(21)], 9)
    exact(p, random.Random(0), method="columns")
    assert stats(p).proved and checked[0] > 10
