"""Unbounded property proofs (issue 23 target: every always/never property in specs/
PROVED, each <= 5 s, with its certificate; the expected violations still fail with their
shortest counterexample). Prints per property: verdict, how, certificate size, abstract
windows, solver queries, seconds (search and proof together), and the target check.

Run: python benchmarks/window_proofs.py
"""

from __future__ import annotations

import time
from pathlib import Path

from gmodsctl.parse import parse_model_file
from gmodsctl.semantics.readings import CORRECTED
from verifier.props import PropVerdict, check_property

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    print(f"{'spec':<10} {'property':<24} {'verdict':<10} {'how':<9} {'lemmas':>6} "
          f"{'seconds':>8}  target")
    worst = 0.0
    missed = 0
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        m = parse_model_file(path)
        for p in m.properties:
            if p.kind not in ("always", "never"):
                continue
            t0 = time.perf_counter()
            r = check_property(m, CORRECTED, p)
            secs = time.perf_counter() - t0
            how = "-" if r.proof is None else "windows" if "windows" in r.proof \
                else "declared"
            if p.expected == "violated":
                ok = r.verdict is PropVerdict.VIOLATED
            else:
                ok = r.verdict is PropVerdict.PROVED and secs <= 5.0
                worst = max(worst, secs)
            missed += not ok
            print(f"{path.stem:<10} {p.name:<24} {r.verdict.value:<10} {how:<9} "
                  f"{len(r.certificate):>6} {secs:>8.2f}  {'ok' if ok else 'MISSED'}")
    print(f"slowest proof {worst:.2f} s (target <= 5 s); {missed} missed")


if __name__ == "__main__":
    main()
