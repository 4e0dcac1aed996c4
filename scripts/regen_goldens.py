"""Regenerate golden outputs from the CLI. Review the diff; never edit goldens by hand.

Each golden's first line is the command that produced it (relative to the repo root).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from click.testing import CliRunner

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from gmodsctl.check.rules import RULES  # noqa: E402
from gmodsctl.cli import cli  # noqa: E402


def golden_cases() -> list[tuple[str, list[str]]]:
    """(golden path, argv) for every spec and invalid model, text and JSON."""
    cases = []
    models = sorted((ROOT / "specs").glob("*.gmods")) + \
        sorted((ROOT / "tests/models/invalid").glob("*.gmods"))
    for m in models:
        rel = m.relative_to(ROOT).as_posix()
        stem = f"{m.parent.name}--{m.stem}"
        code = m.stem.split("--")[0]
        sel = ["--enable", code] if code in RULES and not RULES[code].default else []
        cases.append((f"tests/golden/check/{stem}.txt", ["check", "--strict", *sel, rel]))
        cases.append((f"tests/golden/check/{stem}.json", ["check", "--format", "json", *sel,
                                                          rel]))
    for t in sorted((ROOT / "examples").rglob("*.trace")):
        rel = t.relative_to(ROOT).as_posix()
        stem = rel.removeprefix("examples/").removesuffix(".trace").replace("/", "--")
        cases.append((f"tests/golden/run/{stem}.txt", ["run", "--state", rel]))
        cases.append((f"tests/golden/run/{stem}.jsonl", ["run", "--log", "jsonl", rel]))
    cases.append(("tests/golden/allocate/emergency--lookahead.txt",
                  ["allocate", "--algorithm", "lookahead", "--explain", "specs/emergency.gmods"]))
    cases.append(("tests/golden/allocate/ied--greedy.txt",
                  ["allocate", "--trace", "examples/ied/patrol-and-reassign.trace",
                   "--algorithm", "greedy", "specs/ied.gmods"]))
    for spec in ("ied", "recon", "cms"):
        cases.append((f"tests/golden/render/{spec}.dot",
                      ["render", "--roles", f"specs/{spec}.gmods"]))
        cases.append((f"tests/golden/render/{spec}.mmd",
                      ["render", "--format", "mermaid", f"specs/{spec}.gmods"]))
    cases.append(("tests/golden/render/ied-step30.dot",
                  ["render", "--trace", "examples/ied/patrol-and-reassign.trace",
                   "--step", "30"]))
    return cases


def run(argv: list[str]) -> str:
    result = CliRunner().invoke(cli, argv, catch_exceptions=False)
    return f"# gmodsctl {' '.join(argv)}  (exit {result.exit_code})\n{result.output}"


def main() -> None:
    os.chdir(ROOT)
    for golden, argv in golden_cases():
        path = ROOT / golden
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(run(argv), encoding="utf-8")
    print(f"wrote {len(golden_cases())} goldens")


if __name__ == "__main__":
    main()
