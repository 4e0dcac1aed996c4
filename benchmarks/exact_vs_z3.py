"""Why `exact` is our own search and not z3's Optimize: the same retrieval instances
solved by `exact` and by z3 Optimize over the column formulation that Eq. 4.32 needs
(goodness is a rational function of an agent's whole set, so a solver must see one 0/1
column per agent and multiset of goal kinds: y[a, x] with value F_a(x), one column per
agent, every goal kind covered exactly). Prints the times and checks the optima agree.

Run: python benchmarks/exact_vs_z3.py [max-goals]   (OR-Tools is not a dependency.)
"""

from __future__ import annotations

import itertools
import math
import random
import sys
import time
from pathlib import Path

import z3

from gmodsctl.allocate.base import Problem
from gmodsctl.allocate.exact import Search, exact
from gmodsctl.allocate.exact_dp import _agent_values
from gmodsctl.parse import parse_model_file
from gmodsctl.runtime import Engine

SCALE = 1_000_000
RET = parse_model_file(Path(__file__).resolve().parent.parent / "specs/retrieval.gmods")


def problem(n_retrieve: int, n_relay: int, seed: int) -> Problem:
    e = Engine(RET, reorganize=None)
    e.start({})
    rng = random.Random(seed)
    for i in range(n_retrieve):
        e.event("retrieve", {"task": f"r{i}", "distance": str(rng.randint(1, 10))},
                "Initialize[1]")
    for i in range(n_relay):
        e.event("relay", {"task": f"l{i}"}, "Initialize[1]")
    return e.problem([g for g in e.unassigned_leaves() if not g.startswith("Initialize")])


def z3_optimum(p: Problem, timeout_s: float) -> tuple[float | None, float, int]:
    s = Search(p, random.Random(0), 1, True)
    kinds = sorted({s.kind[g] for g in s.goals})
    counts = [sum(1 for g in s.goals if s.kind[g] == k) for k in kinds]
    role_of = {(a, k): r for k in kinds for a, r in s.options[k]}
    X = [list(x) for x in itertools.product(*[range(c + 1) for c in counts])]
    import numpy as np

    Xa = np.array(X, dtype=np.int64).reshape(-1, len(kinds))
    opt = z3.Optimize()
    opt.set("timeout", int(timeout_s * 1000))
    agents = [a for a in s.order if any((a, k) in role_of for k in kinds)]
    objective = []
    cover: list[list[z3.ArithRef]] = [[] for _ in kinds]
    ys: list[z3.ArithRef]
    columns = 0
    for a in agents:
        f = _agent_values(s, a, kinds, role_of, Xa, [True])
        assert f is not None
        ys = []
        for j, x in enumerate(X):
            if not math.isfinite(f[j]):
                continue
            y = z3.Int(f"y_{a}_{j}")
            opt.add(y >= 0, y <= 1)
            ys.append(y)
            columns += 1
            # micro-units: exact binary fractions make z3's simplex crawl
            objective.append(int(round(float(f[j]) * SCALE)) * y)
            for col, n in enumerate(x):
                if n:
                    cover[col].append(n * y)
        opt.add(z3.Sum(ys) == 1)
    for col, c in enumerate(counts):
        opt.add(z3.Sum(cover[col]) == c)
    opt.maximize(z3.Sum(objective))
    t0 = time.perf_counter()
    r = opt.check()
    dt = time.perf_counter() - t0
    if r != z3.sat:
        return None, dt, columns
    v = opt.model().eval(z3.Sum(objective))
    return v.as_long() / SCALE, dt, columns


def main() -> None:
    top = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    print("goals  exact (s)  z3 Optimize (s)  columns  optima")
    for n in range(4, top + 1, 4):
        n_relay = n * 3 // 10
        p = problem(n - n_relay, n_relay, 0)
        t0 = time.perf_counter()
        exact(p, random.Random(0))
        t_exact = time.perf_counter() - t0
        best = p.exact_stats.best  # type: ignore[attr-defined]
        zv, t_z3, cols = z3_optimum(problem(n - n_relay, n_relay, 0), 120.0)
        agree = "timeout" if zv is None else ("equal" if abs(zv - best) < 1e-4 else
                                              f"DIFFER {zv} vs {best}")
        print(f"{n:>5}  {t_exact:9.3f}  {t_z3:15.2f}  {cols:7,}  {agree}")
        if zv is None:
            break


if __name__ == "__main__":
    main()
