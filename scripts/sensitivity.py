"""The sensitivity study of issue 17: how the setup choices the thesis leaves open move
the retrieval figures (relay tasks per retrieval, queueing, tie-breaking) and the CMS
points of interest (the paper-type mix). Writes docs/results/sensitivity/: the CSVs, one
plot per study, and summary tables that docs/experiments.md quotes.

Run: python scripts/sensitivity.py [retrieval|cms] ...  (about 40 minutes on 2 cores)
Deterministic: every run's seed derives from --seed 0, the setting and the run number.
"""

from __future__ import annotations

import csv
import shutil
import subprocess
import sys
from pathlib import Path

from gmodsctl.experiments.figures import save_figure

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "results" / "sensitivity"
EXE = str(Path(sys.executable).with_name("gmodsctl"))

RETRIEVAL_RUNS = 60
RETRIEVAL = [  # (relays per retrieval, queueing, ties); 6 relays per retrieval makes
    # brute-force-omacs too slow for this study (over 25 min for one setting)
    (0.5, "serial", "fixed"), (2.0, "serial", "fixed"),
    (0.5, "concurrent", "fixed"), (2.0, "concurrent", "fixed"),
    (0.5, "serial", "fresh"), (2.0, "serial", "fresh"),
]
CMS_RUNS = 200
CMS = ["1:1:1", "0:1:0", "1:1:0", "0:1:1", "1:2:1", "1:0:0"]


def _name(relays: float, queueing: str, ties: str) -> str:
    return f"relays{relays:g}-{queueing}-{ties}"


def retrieval() -> None:
    rows = []
    for relays, queueing, ties in RETRIEVAL:
        d = OUT / "retrieval" / _name(relays, queueing, ties)
        if (d / "retrieval-cases.csv").exists() and "--again" not in sys.argv:
            pass  # done by an earlier run of this script (same seed: same numbers)
        else:
            shutil.rmtree(d, ignore_errors=True)
            d.mkdir(parents=True)
            subprocess.run([EXE, "experiment", "retrieval", "--runs", str(RETRIEVAL_RUNS),
                            "--tasks", "5:30", "--seed", "0", "--relays", str(relays),
                            "--queueing", queueing, "--ties", ties,
                            "-o", str(d.relative_to(ROOT))],
                           cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        with open(d / "retrieval-cases.csv") as f:
            cases = list(csv.DictReader(line for line in f if not line.startswith("#")))
        with open(d / "retrieval.csv") as f:
            means = list(csv.DictReader(line for line in f if not line.startswith("#")))
        for c in cases:
            n = c["tasks"]
            m = {r["allocator"]: float(r["mean_completion"]) for r in means if r["tasks"] == n}
            rows.append([relays, queueing, ties, int(n), int(c["czm_worse"]),
                         int(c["czm_equal"]), int(c["czm_better"]), m["omacs"], m["czm"]])
        print(f"retrieval {_name(relays, queueing, ties)} done", flush=True)
    with open(OUT / "retrieval-summary.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["relays_per_retrieval", "queueing", "ties", "tasks", "czm_worse",
                    "czm_equal", "czm_better", "omacs_mean", "czm_mean"])
        w.writerows(rows)
    _plot_retrieval(rows)


def _plot_retrieval(rows: list[list[object]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), dpi=100, sharey=True)
    for ax, (relays, queueing, ties) in zip(axes.ravel(), RETRIEVAL, strict=True):
        mine = [r for r in rows if r[:3] == [relays, queueing, ties]]
        xs = [int(r[3]) for r in mine]  # type: ignore[call-overload]
        for k, (label, off) in enumerate((("CzM worse", -1.2), ("equal", 0.0),
                                          ("CzM better", 1.2))):
            ax.bar([x + off for x in xs], [r[4 + k] for r in mine], width=1.2, label=label)
        ax.set_title(f"{relays:g} relays/retrieval, {queueing}, ties {ties}", fontsize=9)
        ax.set_xlabel("retrieval tasks")
    axes[0][0].set_ylabel(f"runs of {RETRIEVAL_RUNS}")
    axes[0][0].legend(fontsize=8)
    fig.suptitle("Fig. 4.13's cases under each setup choice "
                 f"({RETRIEVAL_RUNS} runs per point, seed 0)", fontsize=11)
    fig.tight_layout()
    for ext in ("png", "svg"):
        save_figure(fig, OUT / f"retrieval.{ext}")
    plt.close(fig)


def cms() -> None:
    lines = []
    for mix in CMS:
        d = OUT / "cms" / mix.replace(":", "-")
        if d.exists():
            shutil.rmtree(d)
        d.mkdir(parents=True)
        done = subprocess.run([EXE, "experiment", "cms", "--section", "4.4.3", "--runs",
                               str(CMS_RUNS), "--seed", "0", "--paper-mix", mix,
                               "-o", str(d.relative_to(ROOT))],
                              cwd=ROOT, check=True, capture_output=True, text=True)
        shutil.rmtree(d / "partial", ignore_errors=True)
        interest = [x for x in done.stdout.splitlines()
                    if not x.startswith(("wrote ", "cms 4.4"))]  # not the progress lines
        lines.append((mix, interest))
        print(f"cms mix {mix} done", flush=True)
    with open(OUT / "cms-summary.txt", "w") as f:
        for mix, interest in lines:
            f.write(f"paper mix poster:short:full = {mix}\n")
            for x in interest:
                f.write(f"  {x}\n")


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    which = [a for a in sys.argv[1:] if not a.startswith("--")] or ["retrieval", "cms"]
    if "cms" in which:
        cms()
    if "retrieval" in which:
        retrieval()
