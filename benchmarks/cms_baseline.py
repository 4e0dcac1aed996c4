"""The CMS experiment against a plain numpy baseline (issue 24, target 4).

The baseline is the same experiment written by hand: the same draws in the same order,
the workload (Eqs. 4.15, 4.16) as an integer index into the table, the Reviewer goodness
(Eq. 4.22 scaled to [0, 1]) as three numpy lines, the same tie rule (``allocate.base.TIE``,
the seeded order) and the same metrics. ``gmodsctl.experiments.cms`` evaluates the
model's PMF and goodness from specs/cms.gmods with the vectorised evaluator instead.

For each algorithm at each paper count the benchmark checks that both give the same
metrics to the last bit (a cross-check of the evaluator as much as a baseline), then
prints the CPU time of each (best of ``repeats``, ``time.process_time``) and the ratio.

Target: the model-driven experiment within 1.5x the baseline's CPU.
Run: python benchmarks/cms_baseline.py [runs] [repeats]
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

import numpy as np

from gmodsctl.allocate.base import TIE
from gmodsctl.experiments.cms import ACCEPTED, QUALITY, REVIEWS, SECTIONS, Setup, run_chunk

WORKLOAD = np.array([10.0, 20.0, 40.0])   # the model's paper_workload: poster, short, full


def goodness(setup: Setup, workload: np.ndarray) -> np.ndarray:
    """Eq. 4.22 scaled to [0, 1], written out: 1 below the reviewer's load, else the
    ratio (as in specs/cms.gmods, so the floating-point operations are the same)."""
    total = workload + setup.stress - setup.incentive
    max_load = 100 * setup.review
    return np.where(total < max_load, 1.0, max_load / np.where(total < max_load, 1.0, total))


def baseline(section: str, papers: int, algorithm: str, runs: int, seed: int,
             setup: Setup) -> dict[str, tuple[int, float, float]]:
    rng = np.random.default_rng(seed)
    n = len(setup.names)
    quality = rng.uniform(*QUALITY, size=(runs, papers))
    kinds = rng.integers(0, 3, size=(runs, papers))
    order_rank = np.argsort(rng.random((runs, n)), axis=1).argsort(axis=1)
    neg_rank = -order_rank
    sums, count = np.zeros((runs, n)), np.zeros((runs, n))
    last = np.zeros((runs, n), dtype=np.int64)
    rows = np.arange(runs)

    def current(s: np.ndarray, c: np.ndarray, lk: np.ndarray) -> np.ndarray:
        w = WORKLOAD[lk]
        return goodness(setup, (s - np.where(c > 0, w, 0.0)) + w)

    g_old = current(sums, count, last) if algorithm == "attributes-enhanced" else None
    capable = (setup.rcf > 0)[None, :]
    reviewers = np.zeros((runs, papers, REVIEWS), dtype=int)
    for i in range(papers):
        k = kinds[:, i]
        inc = WORKLOAD[k]
        taken = np.zeros((runs, n), dtype=bool)
        for j in range(REVIEWS):
            if algorithm == "random":
                key = rng.random((runs, n))
            elif algorithm == "round-robin":
                key = -(count * n + order_rank)
            elif algorithm == "greedy":
                key = setup.rcf[None, :] / (count + 1)
            else:
                g_new = goodness(setup, sums + inc[:, None])
                key = g_new if algorithm == "attributes-greedy" else \
                    g_new * (count + 1) - np.where(count > 0, g_old * count, 0.0)  # type: ignore[operator]
            key = np.where(~taken & capable, key, -np.inf)
            top = key.max(axis=1, keepdims=True) - TIE
            pick = np.argmax(np.where(key >= top, neg_rank, np.iinfo(np.int64).min), axis=1)
            reviewers[:, i, j] = pick
            taken[rows, pick] = True
            sums[rows, pick] += inc
            count[rows, pick] += 1
            last[rows, pick] = k
            if g_old is not None:
                g_old[rows, pick] = _current_one(setup, sums, count, last, pick, rows)
    q_final = 100 * current(sums, count, last)
    qr = np.take_along_axis(q_final, reviewers.reshape(runs, -1), axis=1).reshape(
        runs, papers, REVIEWS)
    scores = quality[:, :, None] + rng.uniform(-1, 1, size=qr.shape) * ((100 - qr) / 2)
    accepted = np.argsort(-scores.mean(axis=2), axis=1)[:, :ACCEPTED]
    ideal = np.argsort(-quality, axis=1)[:, :ACCEPTED]
    acc_q = np.take_along_axis(quality, accepted, axis=1).sum(axis=1)
    ideal_q = np.take_along_axis(quality, ideal, axis=1).sum(axis=1)
    hit = np.zeros((runs, papers), dtype=bool)
    hit[rows[:, None], ideal] = True
    common = hit[rows[:, None], accepted].sum(axis=1) / ACCEPTED * 100
    values = {"score_difference": ideal_q - acc_q, "set_commonality": common,
              "review_quality": qr.reshape(runs, -1).mean(axis=1)}
    return {k: (runs, float(v.sum()), float((v * v).sum())) for k, v in values.items()}


def _current_one(setup: Setup, sums: np.ndarray, count: np.ndarray, last: np.ndarray,
                 pick: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """The quality of the picked reviewer's current reviews (its last paper's goodness)."""
    c, lk, s = count[rows, pick], last[rows, pick], sums[rows, pick]
    w = WORKLOAD[lk]
    excl = s - np.where(c > 0, w, 0.0)
    total = (excl + w) + setup.stress[pick] - setup.incentive[pick]
    max_load = 100 * setup.review[pick]
    return np.where(total < max_load, 1.0, max_load / np.where(total < max_load, 1.0, total))


def cpu(f: Callable[..., object], args: tuple[object, ...], repeats: int
        ) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.process_time()
        out = f(*args)
        best = min(best, time.process_time() - t0)
    return best, out


def main(runs: int, repeats: int) -> None:
    section = "4.4.4"
    setup = Setup.load(section)
    print(f"section {section}, {runs} runs per point, CPU best of {repeats}")
    print(f"{'papers':>6} {'algorithm':<20} {'baseline':>9} {'gmodsctl':>9} {'ratio':>6} same")
    total_b = total_g = 0.0
    for papers in (40, 80, 120):
        for alg in SECTIONS[section]:
            args = (section, papers, alg, runs, 7, setup)
            tb, rb = cpu(baseline, args, repeats)
            tg, rg = cpu(run_chunk, args, repeats)
            total_b, total_g = total_b + tb, total_g + tg
            same = "yes" if rb == rg else "NO"
            print(f"{papers:>6} {alg:<20} {tb:8.3f}s {tg:8.3f}s {tg / tb:5.2f}x {same}")
    print(f"{'all':>6} {'':<20} {total_b:8.3f}s {total_g:8.3f}s {total_g / total_b:5.2f}x "
          "(target 1.5x)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000,
         int(sys.argv[2]) if len(sys.argv) > 2 else 3)
