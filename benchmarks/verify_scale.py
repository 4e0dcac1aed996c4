"""Verifier figures: induction time, obligations/s and peak memory for generated specs of
1,000 goals / 2,000 triggers and 10,000 goals / 20,000 triggers, and bounded model
checking at depth 6 on each shipped spec (under the seeded bug `flat`, where it has work
to do, and under `corrected` with the induction skipped).

Targets (issue 4): 1,000 goals <= 5 s, 10,000 goals <= 60 s; BMC depth 6 <= 30 s per spec.
Run: python benchmarks/verify_scale.py
"""

from __future__ import annotations

import random
import time
import tracemalloc
from pathlib import Path

from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import CORRECTED, semantics
from verifier.bmc import Bmc
from verifier.induction import Induction
from verifier.z3api import Prover, Verdict

ROOT = Path(__file__).resolve().parent.parent


def generate(n_goals: int, seed: int = 0) -> str:
    """A random valid spec: every goal under a random earlier goal; ~2 triggers per goal."""
    rng = random.Random(seed)
    keys = [f"k{i}" for i in range(6)]
    params: list[list[str]] = [["k0", "k1"]]
    parents: list[int | None] = [None]
    triggers: list[str] = []
    kids_of: dict[int, list[int]] = {}
    for i in range(1, n_goals):
        p = rng.randrange(0, i)  # a random recursive tree: depth O(log n)
        parents.append(p)
        extra = rng.sample(keys, rng.randrange(0, 3))
        params.append(sorted(set(params[p]) | set(extra)))
        # two triggers from goals under p (p itself or its earlier children), same keys
        for _ in range(2):
            src = rng.choice([p] + kids_of.get(p, [])[-5:])
            ks = sorted(set(params[i]) - set(params[p]))
            triggers.append(f"trigger e{i}_{len(triggers)}({', '.join(ks)}) : G{src} -> G{i}"
                            if ks else f"trigger e{i}_{len(triggers)} : G{src} -> G{i}")
        kids_of.setdefault(p, []).append(i)
    children: dict[int, list[int]] = {}
    for i, p in enumerate(parents):
        if p is not None:
            children.setdefault(p, []).append(i)
    lines: list[str] = []
    stack: list[tuple[int, int, bool]] = [(0, 0, True)]
    while stack:
        g, depth, opening = stack.pop()
        ind = "  " * depth
        if not opening:
            lines.append(ind + "}")
            continue
        kids = children.get(g, [])
        head = f"{ind}goal G{g}({', '.join(params[g])})"
        if kids:
            lines.append(head + " and {")
            stack.append((g, depth, False))
            stack.extend((k, depth + 1, True) for k in reversed(kids))
        else:
            lines.append(head)
    return "model gen\n" + "\n".join(lines) + "\n" + "\n".join(triggers) + "\n"


def induction(n: int) -> None:
    m = parse_model(generate(n))
    t0 = time.perf_counter()
    rep = Induction(m, CORRECTED, Prover()).run()
    dt = time.perf_counter() - t0
    tracemalloc.start()
    Induction(m, CORRECTED, Prover()).run()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    proved = sum(o.verdict is Verdict.PROVED for o in rep.obligations)
    print(f"{len(m.goals):>6} goals {len(m.triggers):>6} triggers: {dt:6.2f} s, "
          f"{len(rep.obligations):>7} obligations ({proved} proved), "
          f"{len(rep.obligations) / dt:,.0f} obligations/s, {rep.queries} solver queries, "
          f"peak {peak / 2**20:.0f} MiB")


def bmc() -> None:
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model_file(path)
        for name in ("flat", "corrected"):
            t0 = time.perf_counter()
            r = Bmc(m, semantics(name), Prover(), depth=6, instances=2, budget_s=60,
                    max_traces=400_000, workers=2).run()
            cx = r.counterexample
            print(f"  BMC {path.name:16} {name:9} {time.perf_counter() - t0:6.2f} s "
                  f"{r.shapes:>7} traces, complete to depth {r.complete_depth}"
                  + (f", counterexample in {len(cx.steps)} ops" if cx else ""))


if __name__ == "__main__":
    induction(1_000)
    induction(10_000)
    bmc()
