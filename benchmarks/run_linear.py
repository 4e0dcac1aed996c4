"""The interpreter's cost follows what an operation touches, not the history (issue 24,
target 3): waiting instances (``precedes``) pile up and negative triggers fire into a
spec with many finished instances. Prints operations/s at 10k and 100k operations (and
1M with an argument) and the ratio of time per operation.

Target: 10k -> 1M within 110x the time per 100x operations; >= 25k ops/s with the runtime
constraint checker on. Run: python benchmarks/run_linear.py [max_ops]
"""

from __future__ import annotations

import random
import sys
import time

from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine, Refused
from gmodsctl.runtime.constraints import check_instances
from gmodsctl.trace.run import for_long_runs

MODEL = parse_model("""
model linear
goal Root(m) and {
    goal Control(m)
    goal Team(m, team) and {
        goal Lead(m, team)
        goal Member(m, team, slot)
    }
    goal Job(m, slot)
}
trigger team(team) : Control -> Team
trigger member(slot) : Lead -> Member
trigger job(slot) : Control -> Job
trigger drop(slot) : Control -x Job
Lead precedes Member
""")


def run(n: int, check: bool, seed: int = 0) -> float:
    rng = random.Random(seed)
    e = Engine(MODEL, reorganize=None)
    e.start({"m": "x"})
    for t in range(20):
        e.event("team", {"team": f"t{t}"}, "Control[1]")
    jobs = 0
    t0 = time.perf_counter()
    for k in range(n):
        r = rng.random()
        try:
            if r < 0.4:      # a member that waits for its lead (precedes)
                res = e.event("member", {"slot": f"s{k}"}, f"Lead[{rng.randrange(1, 21)}]")
            elif r < 0.7:
                res = e.event("job", {"slot": f"j{k}"}, "Control[1]")
                jobs += 1
            elif r < 0.85:   # a negative trigger into a spec with a long history
                res = e.event("drop", {"slot": f"j{rng.randrange(max(jobs, 1))}"}, "Control[1]")
            else:
                res = e.achieve(f"Job[{rng.randrange(1, jobs + 1)}]") if jobs else \
                    e.event("job", {"slot": f"j{k}"}, "Control[1]")
        except Refused:
            continue
        if check:
            check_instances(MODEL, [e.instances[i] for i in res.touched()
                                    if i in e.instances])
    return time.perf_counter() - t0


def main(top: int) -> None:
    for_long_runs()                     # what `gmodsctl run` does before a trace
    sizes = [n for n in (10_000, 100_000, 1_000_000) if n <= top]
    base: float | None = None
    for n in sizes:
        dt = run(n, check=True)
        per = dt / n
        base = base or per
        print(f"{n:>9,} operations: {dt:6.2f} s, {n / dt:8.0f} ops/s (checking on), "
              f"{per / base:5.2f}x the time per operation at 10k")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000)
