"""Fuzzing (issue 13): mutated models, mutated traces and random option values never
give a traceback or an "internal error", and every command ends in bounded time."""

from __future__ import annotations

import time
from pathlib import Path

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gmodsctl.cli import cli
from tests.conftest import ROOT

SPECS = sorted((ROOT / "specs").glob("*.gmods"))
TRACES = sorted(ROOT.glob("examples/*/*.trace"))
NOISE = st.sampled_from(list('(){}[],:;="\'?.-+*/<>=!@ \n\tx1') + ["=>", "is", "forall",
                                                                   "property", "\x00", "é"])


@st.composite
def mutated(draw: st.DrawFn, files: list[Path]) -> str:
    text = draw(st.sampled_from(files)).read_text(encoding="utf-8")
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, max(len(text) - 1, 0)))
        j = i + draw(st.integers(0, 12))
        text = text[:i] + "".join(draw(st.lists(NOISE, max_size=3))) + text[j:]
    return text


def invoke(*args: str) -> int:
    t0 = time.perf_counter()
    result = CliRunner().invoke(cli, list(args))
    assert time.perf_counter() - t0 < 60, args
    out = result.output + (result.stderr if result.stderr_bytes is not None else "")
    assert "Traceback" not in out and "internal error" not in out, out
    assert result.exit_code in (0, 1, 2, 3), (result.exit_code, out)
    return result.exit_code


FAST = settings(max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


@FAST
@given(mutated(SPECS))
def test_mutated_models(tmp_path: Path, text: str) -> None:
    f = tmp_path / "m.gmods"
    f.write_text(text, encoding="utf-8", errors="surrogatepass")
    for args in (["check", str(f)], ["show", str(f)], ["show", "--format", "json", str(f)],
                 ["verify", "--depth", "2", "--bmc-budget", "2", "--max-states", "500",
                  str(f)]):
        invoke(*args)


@FAST
@given(mutated(TRACES))
def test_mutated_traces(text: str) -> None:
    # the traces' model lines are relative to their folders: run them from a copy there
    for src in TRACES:
        if src.read_text(encoding="utf-8")[:40] == text[:40]:
            break
    f = src.parent / f".fuzz-{time.monotonic_ns()}.trace"
    try:
        f.write_text(text, encoding="utf-8")
        invoke("run", str(f))
        invoke("run", "--keep-going", "--log", "jsonl", str(f))
    finally:
        f.unlink(missing_ok=True)


OPTION_VALUES = st.sampled_from(["0", "-1", "1", "0.001", "nan", "inf", "-inf", "1e999",
                                 "abc", "", "3", "99999999999999999999"])


@FAST
@given(st.sampled_from(["--depth", "--timeout", "--bmc-budget", "--instances",
                        "--max-states"]), OPTION_VALUES)
def test_verify_options(option: str, value: str) -> None:
    invoke("verify", option, value, "--bmc", "never", "--depth", "1",
           str(ROOT / "specs/search.gmods")) if option != "--depth" else \
        invoke("verify", option, value, "--bmc", "never", "--max-states", "200",
               str(ROOT / "specs/search.gmods"))
