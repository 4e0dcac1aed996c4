"""Property checking cost (issue 16 targets): every property shipped in specs/ checked to
depth 6 (<= 30 s per spec), and `robust against loss of 2 agents` over 50 agents
(<= 5 s). Prints per spec: properties, states visited, seconds; and the robust times.

Run: python benchmarks/properties.py [depth]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import CORRECTED
from verifier.props import check_property, robust

ROOT = Path(__file__).resolve().parent.parent


def specs(depth: int) -> None:
    print(f"{'spec':<12} {'properties':>10} {'states':>9} {'seconds':>8}  verdicts")
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model_file(path)
        t0 = time.perf_counter()
        results = [check_property(m, CORRECTED, p, depth) for p in m.properties]
        secs = time.perf_counter() - t0
        states = sum(r.states for r in results)
        verdicts = ", ".join(f"{r.prop.name}={r.verdict.value}" for r in results)
        print(f"{path.stem:<12} {len(results):>10} {states:>9,} {secs:>8.2f}  {verdicts}"
              + ("   OVER 30 s" if secs > 30 else ""))


def robust_50() -> None:
    lines = ["model fleet", "goal Root and { goal Survey goal Carry goal Lift }",
             "capability sensors, arms, wheels",
             "role Surveyor { achieves Survey requires sensors, wheels }",
             "role Carrier { achieves Carry requires arms, wheels }",
             "role Lifter { achieves Lift requires arms }"]
    kinds = ["sensors = 1, wheels = 1", "arms = 1, wheels = 1", "arms = 1",
             "sensors = 1, arms = 1, wheels = 0.5"]
    for i in range(50):
        lines.append(f"agent r{i} {{ possesses {kinds[i % len(kinds)]} }}")
    for n in (1, 2, 13, 25):
        m = parse_model("\n".join([*lines, f"property P : robust against loss of {n} agents"])
                        + "\n")
        t0 = time.perf_counter()
        r = robust(m, m.properties[0])
        secs = time.perf_counter() - t0
        print(f"robust against loss of {n:>2} agents over 50 agents: {r.verdict.value:<9} "
              f"{secs * 1000:8.2f} ms" + (f"  breaking set {len(r.breaking)} agents"
                                          if r.breaking else ""))


if __name__ == "__main__":
    specs(int(sys.argv[1]) if len(sys.argv) > 1 else 6)
    robust_50()
