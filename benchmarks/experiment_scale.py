"""CMS allocation runs per second per core at 40, 80 and 120 papers, for each algorithm
of §4.4.4 (single process, 1,000 runs vectorised). Run: python benchmarks/experiment_scale.py
"""

from __future__ import annotations

import time

from gmodsctl.experiments.cms import SECTIONS, Setup, run_chunk


def main() -> None:
    setup = Setup.load("4.4.4")
    runs = 1000
    for papers in (40, 80, 120):
        for alg in SECTIONS["4.4.4"]:
            t0 = time.perf_counter()
            run_chunk("4.4.4", papers, alg, runs, 1, setup)
            dt = time.perf_counter() - t0
            print(f"{papers:>4} papers {alg:<20} {runs / dt:9.0f} runs/s per core")


if __name__ == "__main__":
    main()
