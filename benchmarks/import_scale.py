"""agentTool III import cost: a 10,000-goal model written as a .goal file (with its role
model) is imported; the same model as .gmods text is parsed. Prints both times and the
ratio (target, issue 12: import <= 2 x parse). Best of 5 runs each.

Run: python benchmarks/import_scale.py [goals...]
"""

from __future__ import annotations

import sys
import time

from gmodsctl.at3 import export_model, read_at3
from gmodsctl.model.printer import model_text
from gmodsctl.parse import parse_model

sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
from lint_scale import generate  # noqa: E402


def best(fn: object, runs: int = 5) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return min(times)


def main(sizes: list[int]) -> None:
    print(f"{'goals':>8} {'.goal KB':>9} {'.gmods KB':>10} {'import s':>9} {'parse s':>8} "
          f"{'ratio':>6}")
    for n in sizes:
        m = parse_model(generate(n))
        # only what aT3 holds, so both sides read the same model
        m = type(m)(m.name, m.title, m.goals, m.triggers, m.precedes, m.capabilities,
                    roles=tuple(type(r)(r.name, r.achieves, r.requires) for r in m.roles))
        ex = export_model(m)
        goal, role = ex.goal_xml.encode(), (ex.role_xml or "").encode()
        text = model_text(m)
        imported = read_at3((goal, "bench.goal"), [(role, "bench.role")])
        assert len(imported.goals) == len(m.goals) and imported.triggers == m.triggers
        t_import = best(lambda g=goal, r=role: read_at3((g, "bench.goal"), [(r, "bench.role")]))
        t_parse = best(lambda t=text: parse_model(t))
        print(f"{len(m.goals):>8} {len(goal) // 1024:>9} {len(text) // 1024:>10} "
              f"{t_import:>9.3f} {t_parse:>8.3f} {t_import / t_parse:>6.2f}")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [1000, 10000])
