"""Allocation figures: goodness evaluations/s (scalar, incremental, vectorised), each
algorithm at 50 agents x 360 goals and 500 agents x 3,600 goals (CMS reviews), and `exact`
on 6 agents x 20 goals of the retrieval model.

Run: python benchmarks/alloc_scale.py
"""

from __future__ import annotations

import random
import time
from pathlib import Path

import numpy as np
from _retrieval import problem, team

from gmodsctl.allocate import Problem, allocate
from gmodsctl.allocate.exact import exact
from gmodsctl.czm.goodness import goodness
from gmodsctl.czm.scalar import AssignmentView, GoalView
from gmodsctl.czm.scoring import cacheable_sums
from gmodsctl.czm.vector import VecEnv, evaluate_vec
from gmodsctl.model import Agent
from gmodsctl.parse import parse_model_file
from gmodsctl.runtime import Engine

ROOT = Path(__file__).resolve().parent.parent
CMS = parse_model_file(ROOT / "specs/cms.gmods")
RET = parse_model_file(ROOT / "specs/retrieval.gmods")
TEAM = team()  # real distances allowed


def evaluations() -> None:
    role = CMS.role_index["Reviewer"]
    goal = GoalView("ReviewPaper", {"paper": "p", "type": "short"})
    others = [AssignmentView("Reviewer", GoalView("ReviewPaper", {"paper": f"q{i}",
                                                                  "type": "full"}))
              for i in range(5)]
    n = 20_000
    t0 = time.perf_counter()
    for _ in range(n):
        goodness(CMS, role, {"review": 1.0}, {"stress": 0, "incentive": 30, "workload": 0},
                 goal, others)
    scalar = n / (time.perf_counter() - t0)
    pmf = CMS.pmf_index["workload_pmf"]
    (node,) = list(cacheable_sums(pmf.body))
    size = 100_000
    env = VecEnv(CMS, size, agent={"review": np.random.default_rng(0).uniform(0.6, 1, size),
                                   "stress": np.zeros(size), "incentive": np.full(size, 30.0)},
                 goal={"type": np.array(["short"] * size, dtype=object)},
                 spec=np.array(["ReviewPaper"] * size, dtype=object),
                 sums={id(node): np.full(size, 100.0)})
    t0 = time.perf_counter()
    wl = evaluate_vec(pmf.body, env)
    env.agent = {**env.agent, "workload": wl}
    evaluate_vec(role.goodness, env)  # type: ignore[arg-type]
    vector = size / (time.perf_counter() - t0)
    print(f"goodness evaluations/s: scalar {scalar:,.0f} (5 assignments, incremental sums "
          f"not used), vectorised {vector:,.0f}")


def cms_problem(agents: int, goals: int) -> tuple[Engine, list[str]]:
    e = Engine(CMS, reorganize=None)
    for name in list(e.org.agents):
        if name not in ("pc_chair", "cms_server"):
            del e.org.agents[name]
    types = ["TenuredProfessor", "AssistantProfessor", "GraduateStudent"]
    for i in range(agents):
        t = CMS.agent_type_index[types[i % 3]]
        e.org.agents[f"r{i}"] = e.org.agents.get(f"r{i}") or __import__(
            "gmodsctl.runtime.organization", fromlist=["AgentState"]).AgentState(
            f"r{i}", t.name, dict(t.possesses), dict(t.has))
    e.start({})
    e.achieve("CollectPapers[1]")
    e.achieve("PartitionPapers[1]")
    rng = random.Random(0)
    for i in range(goals // 3):
        kind = rng.choice(["poster", "short", "full"])
        for _ in range(3):
            e.event("review", {"paper": f"p{i}", "type": kind}, "DistributePapers[1]")
    return e, [g for g in e.unassigned_leaves() if g.startswith("ReviewPaper")]


def algorithms() -> None:
    for agents, goals in ((50, 360), (500, 3_600)):
        for alg in ("random", "round-robin", "greedy", "attributes-greedy",
                    "attributes-enhanced"):
            e, todo = cms_problem(agents, goals)
            p = e.problem(todo, policy="distinct-by:paper")
            t0 = time.perf_counter()
            props = allocate(alg, p, 0)
            dt = time.perf_counter() - t0
            print(f"  {agents:>4} agents x {goals:>5} goals {alg:<20} {dt:7.2f} s "
                  f"({len(props)} assigned, {p.scorer.evaluations:,} goodness evaluations)")


def retrieval_problem(seed: int, real: bool) -> Problem:
    """14 retrievals (distance 1..10, integer or real) and 6 relays, the six agents."""
    return problem(TEAM, 14, 6, seed, real)


def busy_humans(seed: int) -> Problem:
    """The retrieval experiment's perfect agents: six humans (ability 1), each holding two
    tasks already, and a batch of 10 retrievals and 5 relays."""
    e = Engine(RET, reorganize=None)
    for state in e.org.agents.values():
        if "retrieval" in state.possesses:
            state.possesses["retrieval"] = 1.0
            state.has["human"] = 1.0
    e.start({})
    rng = random.Random(seed)
    humans = [a for a in e.org.agents if a != "environment"]
    for a in humans:
        for _ in range(2):
            res = e.event("retrieve", {"task": f"old{a}{_}",
                                       "distance": str(rng.randint(1, 10))}, "Initialize[1]")
            e.assign(a, res.created[0], "Retriever")
    todo = []
    for i in range(10):
        res = e.event("retrieve", {"task": f"r{i}", "distance": str(rng.randint(1, 10))},
                      "Initialize[1]")
        todo.append(res.created[0])
    for i in range(5):
        todo.append(e.event("relay", {"task": f"l{i}"}, "Initialize[1]").created[0])
    return e.problem(todo)


def exact_retrieval(seeds: int = 20) -> None:
    """`exact` on 6 agents x 20 retrieval goals (target 5 s), over seeds; the plain
    branch and bound (pool and dominance off) on seed 0 for comparison."""
    print("exact, 6 agents x 20 retrieval goals (14 retrieve + 6 relay):")
    for real in (False, True):
        times, nodes, proved = [], [], 0
        for seed in range(seeds):
            p = retrieval_problem(seed, real)
            t0 = time.perf_counter()
            exact(p, random.Random(0))
            times.append(time.perf_counter() - t0)
            st = p.exact_stats  # type: ignore[attr-defined]
            nodes.append(st.nodes)
            proved += st.proved
        times.sort()
        nodes.sort()
        label = "real distances   " if real else "integer distances"
        print(f"  {label}: median {times[len(times) // 2]:.2f} s, max {times[-1]:.2f} s; "
              f"nodes median {nodes[len(nodes) // 2]:,}, max {nodes[-1]:,}; "
              f"{proved}/{seeds} proved optimal (gap 0)")
    times = []
    for seed in range(seeds):   # the thesis's 3 agents x 14 goals (3^14 = 4.8 M sets)
        p = retrieval_problem(seed, True)
        p.goals = p.goals[:10] + p.goals[14:18]
        p.agents[:] = [a for a in p.agents if a in ("capable1", "average1", "robot1")]
        t0 = time.perf_counter()
        exact(p, random.Random(0))
        times.append(time.perf_counter() - t0)
    print(f"  3 agents x 14 goals (10 retrieve + 4 relay, real distances): max "
          f"{max(times):.3f} s over {seeds} seeds")
    for seed in range(3):   # no pool: six humans, each already holding two tasks
        rows = []
        for method in ("dp", "search"):
            p = busy_humans(seed)
            t0 = time.perf_counter()
            exact(p, random.Random(0), node_limit=300_000, method=method)
            rows.append(f"{method} {time.perf_counter() - t0:.2f} s "
                        f"({p.notes[-1].split(': ', 1)[1]})")
        print(f"  six busy humans x 15 goals, seed {seed}: " + "; ".join(rows))
    p = retrieval_problem(0, False)
    t0 = time.perf_counter()
    exact(p, random.Random(0), use_pool=False)
    print(f"  seed 0 without pool and dominance: {time.perf_counter() - t0:.1f} s; "
          f"{p.notes[-1]}")


if __name__ == "__main__":
    _ = Agent
    evaluations()
    algorithms()
    exact_retrieval()
