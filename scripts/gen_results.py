"""Regenerate docs/results/: every reproduced figure at a size that runs in minutes (CSV,
PNG, SVG and the manifest of each experiment), so the figures docs/experiments.md
discusses can be seen from a clone. Deterministic: the same seed gives the same CSVs.

Run: python scripts/gen_results.py   (about a minute on 2 cores)
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "results"
EXE = str(Path(sys.executable).with_name("gmodsctl"))

RUNS = [
    ("cms-4.4.3", ["experiment", "cms", "--section", "4.4.3", "--runs", "200", "--seed", "0"]),
    ("cms-4.4.4", ["experiment", "cms", "--section", "4.4.4", "--runs", "200", "--seed", "0"]),
    ("search", ["experiment", "search"]),
    ("search-interleaved", ["experiment", "search", "--deal", "interleaved", "--move", "21",
                            "--search", "100"]),
    ("retrieval", ["experiment", "retrieval", "--runs", "20", "--tasks", "5:30",
                   "--seed", "0"]),
]


def main() -> None:
    for name, args in RUNS:
        d = OUT / name
        if d.exists():
            shutil.rmtree(d)
        d.mkdir(parents=True)
        subprocess.run([EXE, *args, "-o", str(d.relative_to(ROOT))], cwd=ROOT, check=True,
                       stdout=subprocess.DEVNULL)
        shutil.rmtree(d / "partial", ignore_errors=True)  # resume state, not a result
        print(f"wrote {d.relative_to(ROOT)}: {', '.join(sorted(p.name for p in d.iterdir()))}")


if __name__ == "__main__":
    main()
