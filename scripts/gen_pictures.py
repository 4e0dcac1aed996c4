"""Regenerate docs/pictures: one SVG per shipped scenario, drawn by gmodsctl itself (no
Graphviz): every spec's goal model and role model, and the instance trees of the example traces at
their end. Byte-identical for unchanged models (tests/render/test_pictures.py)."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from gmodsctl.parse import parse_model_file  # noqa: E402
from gmodsctl.render.svg import instances_svg, model_svg, role_svg  # noqa: E402
from gmodsctl.trace.parse import parse_trace  # noqa: E402
from gmodsctl.trace.run import resolve_model_path, run_trace  # noqa: E402

OUT = ROOT / "docs" / "pictures"
TRACES = ["examples/recon/appendix-e.trace", "examples/ied/patrol-and-reassign.trace",
          "examples/emergency/script.trace", "examples/or-goals/one-child-wins.trace"]


def pictures() -> dict[str, str]:
    """File name -> SVG text, for every picture docs/pictures holds."""
    out: dict[str, str] = {}
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        model = parse_model_file(path)
        out[f"{path.stem}.svg"] = model_svg(model)
        if model.roles:
            out[f"{path.stem}-roles.svg"] = role_svg(model)
    for rel in TRACES:
        path = ROOT / rel
        trace = parse_trace(path.read_text(encoding="utf-8"), str(path))
        model = parse_model_file(resolve_model_path(trace))
        report = run_trace(trace, model, keep_going=True)
        out[f"{path.stem}-instances.svg"] = instances_svg(report.engine, path.stem)
    return out


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, text in pictures().items():
        (OUT / name).write_text(text, encoding="utf-8")
        print(f"wrote docs/pictures/{name}")


if __name__ == "__main__":
    main()
