"""Reading a long trace in bounded memory (issue 28): a trace of a million lines, mixed
fast-path operations and lines the grammar reads (expects, assignments, escapes), parsed
in a fresh process; prints the peak resident memory and the seconds.

Target: <= 300 MB for 1M lines. Run: python benchmarks/trace_memory.py [lines]
"""

from __future__ import annotations

import random
import subprocess
import sys
import tempfile
from pathlib import Path


def trace(n: int, seed: int = 0) -> str:
    rng = random.Random(seed)
    lines = ['model "bench.gmods"', 'start mission="m", level="LOW"']
    for k in range(n - 2):
        r = rng.random()
        if r < 0.5:
            lines.append(f'event member(slot="s{k}") by Lead[{rng.randrange(1, 21)}]')
        elif r < 0.8:
            lines.append(f'modify Member[{rng.randrange(1, 99)}] slot="x{k}"')
        elif r < 0.9:
            lines.append(f"achieve Member[{rng.randrange(1, 99)}]  // done")
        elif r < 0.97:
            lines.append(f"expect Member[{rng.randrange(1, 99)}] is active")
        else:
            lines.append(f'modify Lead[1] level="\\u00e9{k}"')     # an escape: the grammar
    return "\n".join(lines) + "\n"


PROBE = """
import resource, sys, time
from gmodsctl.trace.parse import parse_trace
text = open(sys.argv[1], encoding="utf-8").read()
t0 = time.perf_counter()
t = parse_trace(text, sys.argv[1])
dt = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{len(t.ops)} operations in {dt:.1f} s, peak {peak:.0f} MB")
"""


def main(n: int) -> None:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "long.trace"
        path.write_text(trace(n), encoding="utf-8")
        size = path.stat().st_size / 2**20
        out = subprocess.run([sys.executable, "-c", PROBE, str(path)], capture_output=True,
                             text=True, check=True)
        print(f"{n:,} lines ({size:.0f} MB): {out.stdout.strip()}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000)
