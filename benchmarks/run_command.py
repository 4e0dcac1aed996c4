"""`gmodsctl run` as a user runs it (issue 13, item 8): a trace file of mixed operations
is parsed, run with the runtime constraint checker and the numbered log (written to
/dev/null), all by the command itself. Prints operations/s with checking on and off.

Targets: 100k mixed operations >= 20k ops/s with checking on; 20,000 events with checking
<= 2 x without. Run: python benchmarks/run_command.py [ops]
"""

from __future__ import annotations

import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MODEL = """model bench
goal Root(mission, level) and {
    goal Control(mission)
    goal Team(mission, level, team) and {
        goal Lead(mission, level, team)
        goal Member(mission, level, team, slot)
    }
}
trigger team(team) : Control -> Team
trigger member(slot) : Lead -> Member
"""


def trace(n: int, events_only: bool, seed: int = 0) -> str:
    """20 teams of growing squads; then modifications, events, achievements."""
    rng = random.Random(seed)
    lines = ['model "bench.gmods"', 'start mission="m", level="LOW"']
    for t in range(20):
        lines.append(f'event team(team="t{t}") by Control[1]')
    members = 0
    for k in range(n - 21):
        r = 0.0 if events_only else rng.random()
        if r < 0.5 or members < 40:
            lines.append(f'event member(slot="s{k}") by Lead[{rng.randrange(1, 21)}]')
            members += 1
        elif r < 0.8:
            lines.append(f'modify Member[{rng.randrange(1, members + 1)}] slot="x{k}"')
        elif r < 0.9:
            lines.append(f'modify Lead[{rng.randrange(1, 21)}] level="{rng.choice("AB")}"')
        else:
            lines.append(f"achieve Member[{rng.randrange(1, members + 1)}]")
    return "\n".join(lines) + "\n"


def timed(path: Path, *flags: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([str(Path(sys.executable).with_name("gmodsctl")), "run", "--keep-going", *flags,
                    str(path)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=False)
    return time.perf_counter() - t0


def main(n: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "bench.gmods").write_text(MODEL)
        for name, events_only, size in (("mixed", False, n), ("events", True, 20_000)):
            f = d / f"{name}.trace"
            f.write_text(trace(size, events_only))
            on = timed(f)
            off = timed(f, "--no-check-constraints")
            print(f"{name:<7} {size:>7,} ops: checking on {on:6.2f} s ({size / on:8,.0f} ops/s)"
                  f", off {off:6.2f} s ({size / off:8,.0f} ops/s), ratio {on / off:4.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000)
