"""`exact` at scale (issue 17, item 7): 6 x 20, 8 x 30 and 10 x 50 retrieval problems with
real distances (no two goals alike), solved by `exact` (auto: the branch and bound for its
first nodes, then columns) and cross-checked by OR-Tools CP-SAT over an independently built
set-partitioning formulation:

- robot scores ignore load (Eqs. 4.24, 4.26 give robots no workload or fatigue) and human
  goodness never rises with load, so some optimum gives each human only goals it scores
  better than the best robot *given the rest of its set*; every such set is enumerated here
  with plain itertools-style recursion and scored through the scorer (Eq. 4.32 restricted
  to the agent);
- CP-SAT chooses at most one set per human, each goal in at most one chosen set, the rest
  to the best robot; objective scaled to integers (1e-6).

Prints per instance: exact's time, method and objective; CP-SAT's time and objective; and
whether they agree (|difference| < 1e-4, the scaling). Run:

    pip install -e ".[bench]"      # OR-Tools: a benchmark-only dependency
    python benchmarks/exact_scale.py [seeds]            # 6 x 20 to 10 x 50
    python benchmarks/exact_scale.py [seeds] --large    # 16 x 120 to 20 x 200 (issue 24)

Without OR-Tools the cross-check is skipped and says so.
"""

from __future__ import annotations

import random
import statistics
import sys
import time

from _retrieval import problem, team

from gmodsctl.allocate.base import Problem
from gmodsctl.allocate.exact import exact
from gmodsctl.czm.scalar import AssignmentView

SIZES = [  # (capable, average, robots, retrievals, relays)
    (2, 2, 2, 14, 6),
    (3, 3, 2, 21, 9),
    (3, 3, 4, 35, 15),
    (4, 4, 2, 35, 15),
]
LARGE = [  # issue 24, target 5: up to 20 agents x 200 goals, one seed, a node limit
    (6, 6, 4, 84, 36),
    (7, 7, 4, 112, 48),
    (8, 8, 4, 140, 60),
]
LARGE_NODES = 200_000
"""The node limit of the large runs (a count, so the answer is the same on any machine):
at 20 x 200 about a minute here, with the bound and gap printed when it is reached."""
SCALE = 1_000_000


def human_sets(p: Problem, agent: str) -> list[tuple[float, tuple[str, ...], list[str]]]:
    """(value, goals, roles) of every set whose members all beat the best robot."""
    robots = [a for a in p.agents if a.startswith("robot")]
    best_robot = {g: max(p.score(r, role, g) for r in robots for role in p.roles_for(g))
                  for g in p.goals}
    goals = sorted(p.goals)
    role = {g: p.roles_for(g)[0] for g in goals}
    out: list[tuple[float, tuple[str, ...], list[str]]] = []

    def value(members: tuple[str, ...]) -> list[float]:
        vals = []
        for g in members:
            extra = [AssignmentView(role[h], p.views[h]) for h in members if h != g]
            vals.append(p.scorer.score(agent, role[g], p.views[g], extra).value)
        return vals

    def grow(members: tuple[str, ...], start: int) -> None:
        for i in range(start, len(goals)):
            new = members + (goals[i],)
            vals = value(new)
            if all(v > best_robot[g] + 1e-12 for v, g in zip(vals, new, strict=True)):
                out.append((sum(vals), new, [role[g] for g in new]))
                grow(new, i + 1)

    grow((), 0)
    return out


def cp_sat(p: Problem) -> tuple[float, float]:
    from ortools.sat.python import cp_model

    robots = [a for a in p.agents if a.startswith("robot")]
    humans = [a for a in p.agents if a not in robots and a != "environment"]
    best_robot = {g: max(p.score(r, role, g) for r in robots for role in p.roles_for(g))
                  for g in p.goals}
    t0 = time.perf_counter()
    model = cp_model.CpModel()
    cover: dict[str, list[object]] = {g: [] for g in p.goals}
    terms = []
    by_type: dict[tuple[float, ...], list[tuple[float, tuple[str, ...], list[str]]]] = {}
    for h in humans:
        led = p.scorer.ledgers[h]
        key = tuple(sorted(led.possesses.items())) + tuple(sorted(led.has.items()))
        sets = by_type.setdefault(key, human_sets(p, h))  # type: ignore[arg-type]
        xs = []
        for j, (v, members, _) in enumerate(sets):
            x = model.NewBoolVar(f"x_{h}_{j}")
            xs.append(x)
            gain = v - sum(best_robot[g] for g in members)
            terms.append(round(gain * SCALE) * x)
            for g in members:
                cover[g].append(x)
        model.AddAtMostOne(xs)
    for xs in cover.values():
        if xs:
            model.AddAtMostOne(xs)
    model.Maximize(sum(terms))
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 2
    solver.parameters.random_seed = 0
    status = solver.Solve(model)
    assert status == cp_model.OPTIMAL, solver.StatusName(status)
    value = solver.ObjectiveValue() / SCALE + sum(best_robot.values())
    return value, time.perf_counter() - t0


def main(seeds: int = 6, large: bool = False) -> None:
    try:
        import ortools  # noqa: F401
        have_cp = True
    except ImportError:
        have_cp = False
        print("OR-Tools not installed (pip install -e '.[bench]'): no cross-check")
    sizes, limit = (LARGE, LARGE_NODES) if large else (SIZES, None)
    for c, a, r, nret, nrel in sizes:
        m = team(c, a, r)
        times, agree = [], 0
        print(f"{c + a + r} agents ({c} capable, {a} average, {r} robots) x "
              f"{nret + nrel} goals ({nret} retrievals, {nrel} relays):")
        for seed in range(seeds):
            p = problem(m, nret, nrel, seed)
            t0 = time.perf_counter()
            if limit is None:
                exact(p, random.Random(0))
            else:
                exact(p, random.Random(0), node_limit=limit)
            dt = time.perf_counter() - t0
            times.append(dt)
            st = p.exact_stats  # type: ignore[attr-defined]
            line = (f"  seed {seed}: exact {dt:5.2f} s {'proved' if st.proved else 'NOT proved'}"
                    f" {st.best:.6f} [{p.notes[-1].split(':')[0]}]")
            if not st.proved:
                line += (f" (node limit {limit:,}: bound {st.bound:.6f}, gap "
                         f"{100 * st.gap:.3f} %)")
            if have_cp:
                v, t = cp_sat(problem(m, nret, nrel, seed))
                if st.proved:
                    ok = abs(v - st.best) < 1e-4
                    verdict = "agrees" if ok else "DIFFERS"
                else:   # the optimum must lie between exact's incumbent and its bound
                    ok = st.best <= v + 1e-4 and v <= st.bound + 1e-4
                    verdict = (f"within exact's bound, incumbent "
                               f"{100 * (v - st.best) / v:.3f} % below it" if ok
                               else "OUTSIDE exact's bound")
                agree += ok
                line += f"; CP-SAT {t:5.2f} s {v:.6f} {verdict}"
            print(line)
        print(f"  exact median {statistics.median(times):.2f} s, max {max(times):.2f} s"
              + (f"; CP-SAT agrees on {agree}/{seeds}" if have_cp else ""))


if __name__ == "__main__":
    args = [x for x in sys.argv[1:] if x != "--large"]
    main(int(args[0]) if args else (1 if "--large" in sys.argv else 6), "--large" in sys.argv)
