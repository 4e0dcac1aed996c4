"""Linter scaling: generated models of 1k, 10k, 100k goals (with triggers, params,
roles). Prints the whole check (parse, model, every rule) beside a bare lark LALR parse
with positions of the same text, the ratio, time growth and peak memory per line.

Targets (issue 2): check <= 1.3 x bare parse; 10x goals <= 11x time; <= 1 KB/line.
Run: python benchmarks/lint_scale.py [sizes...]
"""

from __future__ import annotations

import sys
import time
import tracemalloc

from gmodsctl.check.lint import lint_text
from gmodsctl.parse.gmods import bare_parser


def generate(n_goals: int, seed: int = 0) -> str:
    """A valid model: a root, teams of 10 leaves each; every team's leaves after the first
    are triggered by the first, with parameters; one role per team."""
    lines = ["model bench", "capability work, move", "attribute fatigue : quality lower",
             "goal Root(mission) and {"]
    teams = max(n_goals // 11, 1)
    triggers, roles = [], []
    for t in range(teams):
        lines.append(f"    goal Team{t}(mission) and {{")
        lines.append(f"        goal Lead{t}(mission)")
        for i in range(1, 10):
            lines.append(f"        goal Task{t}_{i}(mission, spot)")
            triggers.append(f"trigger go{t}_{i}(spot) : Lead{t} -> Task{t}_{i}")
        lines.append("    }")
        leaves = ", ".join([f"Lead{t}"] + [f"Task{t}_{i}" for i in range(1, 10)])
        roles.append(f"role Worker{t} {{ achieves {leaves} requires work, move needs fatigue "
                     f"goodness = if agent.fatigue > 0.5 then 0 else agent.work * agent.move }}")
    lines.append("}")
    lines += triggers + roles
    lines.append("agents w[1..10] { possesses work = 1, move = 1 has fatigue = 0 }")
    return "\n".join(lines) + "\n"


def timed(fn, *args):  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best


def main(sizes: list[int]) -> None:
    bare = bare_parser()
    print(f"{'goals':>8} {'lines':>8} {'bare parse s':>13} {'check s':>9} {'ratio':>6} "
          f"{'growth':>7} {'peak KB/line':>13}")
    prev = None
    for n in sizes:
        text = generate(n)
        nlines = text.count("\n")
        result = lint_text(text)
        assert not result.diagnostics, result.diagnostics[:3]
        t_bare = timed(bare.parse, text)
        t_check = timed(lint_text, text)
        tracemalloc.start()
        lint_text(text)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        growth = f"{t_check / prev:.1f}x" if prev else "-"
        prev = t_check
        print(f"{n:>8} {nlines:>8} {t_bare:>13.3f} {t_check:>9.3f} {t_check / t_bare:>6.2f} "
              f"{growth:>7} {peak / 1024 / nlines:>13.2f}")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [1_000, 10_000, 100_000])
