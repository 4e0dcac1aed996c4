"""Interpreter figures: operations/s on a trace of 100k mixed operations, the time of one
modify at the root of a 100k-instance tree, how a modify's cost follows the affected
subtree, and memory per instance.

Targets (issue 3): >= 50k ops/s; root modify <= 0.2 s; modify cost linear in the affected
subtree; <= 2 KB per instance. Run: python benchmarks/interp_scale.py
"""

from __future__ import annotations

import random
import time
import tracemalloc

from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine, Refused

MODEL = parse_model("""
model bench
goal Root(mission, level) and {
    goal Control(mission)
    goal Team(mission, level, team) and {
        goal Lead(mission, level, team)
        goal Member(mission, level, team, slot)
    }
}
trigger team(team) : Control -> Team
trigger member(slot) : Lead -> Member
capability work
role Worker { achieves Lead, Member requires work }
agents w[1..50] { possesses work = 1 }
""")


def build(n_instances: int) -> Engine:
    e = Engine(MODEL, reorganize=None)
    e.start({"mission": "m", "level": "LOW"})
    teams = max(n_instances // 102, 1)
    for t in range(teams):
        e.event("team", {"team": f"t{t}"}, "Control[1]")
        for s in range(100):
            e.event("member", {"slot": str(s)}, f"Lead[{t + 1}]")
    return e


def mixed_ops(n: int, seed: int = 0) -> float:
    e = build(2_000)
    rng = random.Random(seed)
    leads = [i for i in e.instances if i.startswith("Lead")]
    members = [i for i in e.instances if i.startswith("Member")]
    t0 = time.perf_counter()
    done = 0
    for k in range(n):
        r = rng.random()
        try:
            if r < 0.4:
                e.modify(rng.choice(members), {"slot": str(k)})
            elif r < 0.6:
                lead = rng.choice(leads)
                e.event("member", {"slot": f"x{k}"}, lead)
            elif r < 0.8:
                e.assign(f"w{rng.randrange(1, 51)}", rng.choice(members))
            elif r < 0.9:
                e.modify(rng.choice(leads), {"level": rng.choice(["LOW", "HIGH"])})
            else:
                e.achieve(rng.choice(members))
            done += 1
        except Refused:
            done += 1
    return n / (time.perf_counter() - t0)


def main() -> None:
    print(f"mixed operations/s (100k ops, 2k-instance tree): {mixed_ops(100_000):,.0f}")
    for n in (10_000, 100_000):
        tracemalloc.start()
        e = build(n)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        count = len(e.instances)
        t0 = time.perf_counter()
        res = e.modify("Root[1]", {"level": "HIGH"})
        t_root = time.perf_counter() - t0
        lead = "Team[1]"
        t0 = time.perf_counter()
        sub = e.modify(lead, {"level": "LOW"})
        t_sub = time.perf_counter() - t0
        print(f"{count:>7} instances: root modify {t_root:.3f} s ({len(res.changed)} changed);"
              f" one team's modify {t_sub * 1000:.2f} ms ({len(sub.changed)} changed); "
              f"peak memory {peak / count:.0f} B/instance")


if __name__ == "__main__":
    main()
