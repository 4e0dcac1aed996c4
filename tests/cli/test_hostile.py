"""Hostile inputs (issue 13): every one gets a located diagnostic or a usage error within
bounded time, never a traceback or an internal error, and nothing is proved or run."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from gmodsctl.cli import cli

DUPLICATE = "model d\ngoal R and {\n  goal A(k)\n  goal A(k)\n}\n"
UNDECLARED = "model u\ngoal R and {\n  goal A\n}\ntrigger go : A -> Nope\n"
HUGE_RANGE = "model h\ngoal R\nagents a[1..99999999999]\n"
HUGE_NUMBER = "model n\ngoal R\nrole X { achieves R goodness = 1e999999 }\n"
TABLE_KEY = "model t\ngoal R\ntable T = { 1e999: 1 }\n"


def invoke(*args: str) -> tuple[int, str]:
    t0 = time.perf_counter()
    result = CliRunner().invoke(cli, list(args))
    assert time.perf_counter() - t0 < 60
    out = result.output + (result.stderr if result.stderr_bytes is not None else "")
    assert "Traceback" not in out and "internal error" not in out, out
    return result.exit_code, out


@pytest.mark.parametrize("text,code", [(HUGE_RANGE, "limit"), (HUGE_NUMBER, "syntax"),
                                       (TABLE_KEY, "syntax"), (DUPLICATE, "duplicate"),
                                       (UNDECLARED, "unknown-name")])
@pytest.mark.parametrize("command", ["check", "verify", "show"])
def test_bad_models_are_located(tmp_path: Path, text: str, code: str, command: str) -> None:
    f = tmp_path / "m.gmods"
    f.write_text(text)
    exit_code, out = invoke(command, str(f))
    if command == "show" and code in ("duplicate", "unknown-name"):
        assert exit_code == 0  # it parses; show prints what is there
        return
    assert exit_code == 1, out
    assert f"{f}:" in out and f"[{code}]" in out
    assert "PROVED" not in out


def test_run_refuses_a_model_with_errors(tmp_path: Path) -> None:
    (tmp_path / "u.gmods").write_text(UNDECLARED)
    t = tmp_path / "u.trace"
    t.write_text('model "u.gmods"\nstart\nevent go by A[1]\n')
    exit_code, out = invoke("run", str(t))
    assert exit_code == 1 and "[unknown-name]" in out and "nothing was run" in out


@pytest.mark.parametrize("opt,value", [("--timeout", "nan"), ("--timeout", "inf"),
                                       ("--timeout", "0"), ("--bmc-budget", "nan"),
                                       ("--bmc-budget", "-1")])
def test_option_values_are_validated(opt: str, value: str) -> None:
    exit_code, out = invoke("verify", opt, value, "specs/search.gmods")
    assert exit_code == 2 and opt in out


def test_counterexample_path_is_validated(tmp_path: Path) -> None:
    exit_code, out = invoke("verify", "--counterexample", str(tmp_path), "specs/search.gmods")
    assert exit_code == 2 and "is a folder" in out


def test_device_files_are_refused() -> None:
    for command in ("check", "verify", "show"):
        exit_code, out = invoke(command, "/dev/zero")
        assert exit_code == 2 and "not a regular file" in out


DEEP_NOT = "model d\ngoal R and { goal A }\nproperty P : always " + "not " * 3000 + \
    "A is active\n"
DEEP_QUANT = "model d\ngoal R and { goal A }\nproperty P : always " + \
    " ".join(f"forall v{i} in goals:" for i in range(400)) + " A is active\n"
WIDE_QUANT = "model d\ngoal R and { goal A }\nproperty P : always forall " + \
    ", ".join(f"v{i}" for i in range(60)) + " in goals: A is active\n"


@pytest.mark.parametrize("text,code", [(DEEP_NOT, "nesting"), (DEEP_QUANT, "nesting"),
                                       (WIDE_QUANT, "limit")])
@pytest.mark.parametrize("command", ["check", "verify"])
def test_hostile_properties_are_located(tmp_path: Path, text: str, code: str,
                                        command: str) -> None:
    f = tmp_path / "p.gmods"
    f.write_text(text)
    exit_code, out = invoke(command, str(f))
    assert exit_code == 1 and f"[{code}]" in out, out
