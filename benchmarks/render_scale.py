"""Drawing large models: the goal-model SVG (``render --format svg``), the role-model
SVG and the page (``view``), in process, at growing sizes. Cost per goal should stay
flat (linear): label placement looked at every placed rectangle for each label, and
each goal's description scanned every trigger, role and property, so at 4,000 goals
``view`` took 39 s and at 10,000 167 s (session 16).

Run: python benchmarks/render_scale.py [goals ...]   (default 1000 4000 10000)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from lint_scale import generate  # noqa: E402

from gmodsctl.parse import parse_model  # noqa: E402
from gmodsctl.render.page import page_html  # noqa: E402
from gmodsctl.render.svg import model_svg, role_svg  # noqa: E402


def main(sizes: list[int]) -> None:
    first: dict[str, float] = {}
    print(f"{'goals':>7} {'goal svg':>10} {'role svg':>10} {'page':>10}   per goal (page)")
    for n in sizes:
        m = parse_model(generate(n))
        row = {}
        for label in ("goal", "role", "page"):
            t0 = time.perf_counter()
            if label == "goal":
                model_svg(m)
            elif label == "role":
                role_svg(m)
            else:
                page_html(m, [])
            row[label] = time.perf_counter() - t0
        per = row["page"] / len(m.goals) * 1e6
        first.setdefault("page", per)
        print(f"{len(m.goals):>7} {row['goal']:>9.2f}s {row['role']:>9.2f}s "
              f"{row['page']:>9.2f}s   {per:.0f} us ({per / first['page']:.2f}x the first "
              "size's; target: flat)")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [1000, 4000, 10000])
