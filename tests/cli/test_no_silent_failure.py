"""No silent failures (issue 14): a failing run says so on stderr whatever --log says; an
option that does not apply, or a step out of range, is a usage error naming why."""

from __future__ import annotations

from click.testing import CliRunner

from gmodsctl.cli import cli
from tests.conftest import ROOT

FIG = str(ROOT / "examples/errata/fig525.trace")
IED = str(ROOT / "examples/ied/patrol-and-reassign.trace")


def invoke(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(cli, list(args))
    return r.exit_code, r.stdout, r.stderr


def test_failing_run_with_log_none_reports_on_stderr() -> None:
    code, out, err = invoke("run", "--log", "none", "--semantics", "flat", FIG)
    assert code == 1 and out == "" and "step 3 failed: C5.3 violated" in err
    code, out, err = invoke("run", "--log", "jsonl", "--semantics", "flat", FIG)
    assert code == 1 and "step 3 failed" in err


def test_format_json_without_state_is_a_usage_error() -> None:
    code, _, err = invoke("run", "--format", "json", FIG)
    assert code == 2 and "--state" in err


def test_render_step_out_of_range_or_without_trace() -> None:
    for step in ("99", "-5"):
        code, _, err = invoke("render", "--trace", IED, "--step", step)
        assert code == 2 and "out of range" in err
    code, _, err = invoke("render", str(ROOT / "specs/ied.gmods"), "--step", "3")
    assert code == 2 and "--step N needs --trace" in err
    code, out, _ = invoke("render", "--trace", IED, "--step", "3")
    assert code == 0 and out.startswith("digraph")


def test_a_trace_where_a_model_goes_and_back() -> None:
    code, _, err = invoke("show", IED)
    assert code == 2 and "is a trace file" in err and "gmodsctl run" in err
    code, _, err = invoke("run", str(ROOT / "specs/ied.gmods"))
    assert code == 2 and "is a model file" in err


def test_unknown_names_in_roles_point_at_the_name_with_a_suggestion(tmp_path: object) -> None:
    from pathlib import Path

    f = Path(str(tmp_path)) / "u.gmods"
    f.write_text("model u\ngoal Root and {\n    goal CheckMembership\n}\ncapability c\n"
                 "role Clerk {\n    achieves CheckMembershp\n    requires c\n}\n")
    code, out, _ = invoke("check", str(f))
    assert code == 1 and ":7:14: error[unknown-name]" in out
    assert "did you mean 'CheckMembership'?" in out


def test_an_unclosed_brace_is_reported_where_it_was_opened(tmp_path: object) -> None:
    from pathlib import Path

    f = Path(str(tmp_path)) / "u.gmods"
    f.write_text("model m\ngoal Root and {\n    goal A and {\n        goal B\n    goal C\n}\n"
                 "trigger go : A -> C\n")
    code, out, _ = invoke("check", str(f))
    assert code == 1 and ":3:16: error[syntax]: the '{' of `goal A and` opened at line 3 " \
        "is never closed" in out


def test_output_into_a_closed_pipe_is_not_an_internal_error() -> None:
    import subprocess
    import sys
    from pathlib import Path

    exe = str(Path(sys.executable).with_name("gmodsctl"))
    big = Path(str(ROOT)) / "tests" / ".pipe.gmods"
    big.write_text("model big\ngoal Root and {\n" + "".join(f"    goal G{i}\n"
                                                          for i in range(20000)) + "}\n")
    p = subprocess.Popen([exe, "show", "--format", "gmods", str(big)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout is not None and p.stderr is not None
    p.stdout.read(10)
    p.stdout.close()
    err = p.stderr.read().decode()
    p.wait()
    big.unlink()
    assert p.returncode in (0, 141) and "internal error" not in err and "Traceback" not in err, err
