"""Startup cost (issue 15, item 4): `gmodsctl --version` and `gmodsctl check
specs/ied.gmods` beside `python -c pass`, the best of 15 runs each, with the grammar cache
warm. The commands are run in turn, round after round (`python -c pass` among them), so
that a slow minute of the machine slows every command alike instead of one.
`check` twice: with the result cache (the file unchanged since the last check: pre-commit,
CI re-runs, an editor's save) and without it (GMODSCTL_NO_RESULT_CACHE=1: a parse and every rule).
Targets: --version <= 5x, check <= 8x the bare interpreter (issue 15; issue 24 asks the
8x without the result cache). The rows "dataclasses exec'd" are the same commands with
GMODSCTL_DATACLASS_EXEC=1: the standard library making every dataclass method by `exec`
instead of from gmodsctl/_dataclass_code.py (what that module saves). Last, `check
--no-cache` of a generated 10,000-goal model (issue 24: <= 0.8 s). The package is
byte-compiled first, as an install has it.

Run: python benchmarks/startup.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXE = str(Path(sys.executable).with_name("gmodsctl"))


def best(cmd: list[str], runs: int = 7, env: dict[str, str] | None = None) -> float:
    return bests([(cmd, env or {})], runs)[0]


def bests(cmds: list[tuple[list[str], dict[str, str]]], runs: int = 15) -> list[float]:
    """The best time of each command, the commands run in turn ``runs`` times."""
    out: list[list[float]] = [[] for _ in cmds]
    for _ in range(runs):
        for times, (cmd, env) in zip(out, cmds, strict=True):
            t0 = time.perf_counter()
            subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, check=False,
                           env={**os.environ, **env})
            times.append(time.perf_counter() - t0)
    return [min(times) for times in out]


def main() -> None:
    # bytecode as a regular install has it (pip compiles what it installs; an editable
    # install writes it on first import unless PYTHONDONTWRITEBYTECODE is set, as it is
    # on this machine): without it every run compiles the package again
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "gmodsctl")],
                   check=True, stdout=subprocess.DEVNULL)
    check = [EXE, "check", "specs/ied.gmods"]
    no_cache = {"GMODSCTL_NO_RESULT_CACHE": "1"}
    exec_ = {"GMODSCTL_DATACLASS_EXEC": "1"}
    with tempfile.TemporaryDirectory() as tmp:   # issue 24: a start-only run <= 6x
        trace = Path(tmp) / "start.trace"
        trace.write_text(f'model "{ROOT / "specs/ied.gmods"}"\nstart\n')
        run = [EXE, "run", str(trace)]
        rows = [("python -c pass", [sys.executable, "-c", "pass"], {}, ""),
                ("gmodsctl --version", [EXE, "--version"], {}, "target 5x"),
                ("check ied (result cached)", check, {}, "target 8x"),
                ("check ied (no result cache)", check, no_cache, "target 8x"),
                ("  dataclasses exec'd", check, {**no_cache, **exec_}, ""),
                ("run of a start-only trace", run, {}, "target 6x"),
                ("  dataclasses exec'd", run, exec_, "")]
        times = bests([(cmd, env) for _, cmd, env, _ in rows])
    bare = times[0]
    print(f"{rows[0][0]:<28} {bare * 1000:7.1f} ms")
    for (label, _, _, target), t in zip(rows[1:], times[1:], strict=True):
        print(f"{label:<28} {t * 1000:7.1f} ms  ({t / bare:4.1f} x{'; ' if target else ''}"
              f"{target})")


def large() -> None:
    """Issue 24, target 2: `check` of a 10,000-goal model as a process, without the result
    cache, <= 0.8 s (best of 5)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from lint_scale import generate

    with tempfile.TemporaryDirectory() as tmp:
        big = Path(tmp) / "big.gmods"
        big.write_text(generate(10_000))
        t = best([EXE, "check", "--no-cache", str(big)], runs=5)
        print(f"{'check, 10,000 goals, cold':<28} {t * 1000:7.1f} ms  (target 800 ms)")


if __name__ == "__main__":
    main()
    large()
