"""Properties at scale (issue 23 target: `verify` of a 10,000-goal generated model with 20
properties <= 60 s on 2 cores). The model is benchmarks/verify_scale.py's generator; the
20 properties are `always forall x in G: x is active => parent(x) is active` for 20
seeded random goals G (the shape the window proofs cover). Prints per property: verdict,
seconds; then the total, with and without the constraint proofs.

Run: python benchmarks/verify_props_scale.py [goals] [properties]
"""

from __future__ import annotations

import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from verify_scale import generate  # noqa: E402

from gmodsctl.parse import parse_model  # noqa: E402
from gmodsctl.semantics.readings import CORRECTED  # noqa: E402
from verifier.run import Options, verify_model  # noqa: E402


def model_text(goals: int, props: int, seed: int = 0) -> str:
    rng = random.Random(seed)
    text = generate(goals, seed)
    picks = sorted(rng.sample(range(1, goals), props))
    return text + "".join(f"property P{i} : always forall x in G{i}: x is active => "
                          "parent(x) is active\n" for i in picks)


def main(goals: int, props: int) -> None:
    m = parse_model(model_text(goals, props))
    names = tuple(p.name for p in m.properties)
    t0 = time.perf_counter()
    rep = verify_model(m, "<gen>", CORRECTED, Options(properties=names, czm=False))
    only = time.perf_counter() - t0
    for r in rep.props:
        print(f"{r.prop.name:<8} {r.verdict.value:<16} {r.seconds:7.2f} s  "
              f"{(r.proof or '')[:60]}")
    print(f"{goals} goals, {props} properties: {only:.1f} s (target <= 60 s)")
    t0 = time.perf_counter()
    verify_model(m, "<gen>", CORRECTED, Options(czm=False))
    print(f"with C5.1-C5.5 too: {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000,
         int(sys.argv[2]) if len(sys.argv) > 2 else 20)
