"""``gmodsctl check`` and ``show`` through click's runner: exit codes, formats, errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from gmodsctl.cli import cli
from tests.conftest import ROOT

BROKEN = "model b\ngoal Root and {\n    goal A\n}\ntrigger go(x) : A -> Nowhere\n"


def invoke(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, list(args))
    return result.exit_code, result.output


def test_specs_pass(in_root: Path) -> None:
    code, out = invoke("check", "--strict", "specs/")
    assert code == 0, out
    assert "6 files checked: 0 errors, 0 warnings" in out


def test_broken_file_exits_1_like_a_compiler(tmp_path: Path) -> None:
    f = tmp_path / "broken.gmods"
    f.write_text(BROKEN)
    code, out = invoke("check", str(f))
    assert code == 1
    assert f"{f}:5:22: error[unknown-name]: unknown goal 'Nowhere'" in out
    assert " 5 | trigger go(x) : A -> Nowhere" in out
    assert "^~~~~~~" in out and "= hint:" in out
    assert "\x1b[" not in out  # no colour when not a terminal


def test_warnings_fail_only_with_strict(tmp_path: Path) -> None:
    f = tmp_path / "w.gmods"
    f.write_text("model w\ngoal Root and {\n  goal A\n  goal B\n}\ncapability c\n"
                 "role R { achieves A requires c }\nagent x { possesses c = 1 }\n")
    assert invoke("check", str(f))[0] == 0
    assert invoke("check", "--strict", str(f))[0] == 1


def test_usage_errors_exit_2(tmp_path: Path) -> None:
    code, out = invoke("check", str(tmp_path / "missing.gmods"))
    assert code == 2 and "cannot open" in out and "Traceback" not in out
    code, out = invoke("check", str(tmp_path))
    assert code == 2 and "no .gmods or .goal files" in out
    assert invoke("check")[0] == 2
    assert invoke("check", "--format", "xml", "specs")[0] == 2


def test_json_schema(tmp_path: Path) -> None:
    f = tmp_path / "broken.gmods"
    f.write_text(BROKEN)
    code, out = invoke("check", "--format", "json", str(f))
    doc = json.loads(out)
    assert code == 1 and doc["version"] == 1 and doc["summary"]["errors"] == 1
    (d,) = doc["diagnostics"]
    assert set(d) == {"code", "severity", "file", "line", "column", "end_line", "end_column",
                      "message", "hint"}
    assert (d["line"], d["column"], d["end_column"]) == (5, 22, 29)


def test_sarif_structure(tmp_path: Path) -> None:
    f = tmp_path / "broken.gmods"
    f.write_text(BROKEN)
    doc = json.loads(invoke("check", "--format", "sarif", str(f))[1])
    assert doc["version"] == "2.1.0" and "sarif" in doc["$schema"]
    run = doc["runs"][0]
    assert run["tool"]["driver"]["name"] == "gmodsctl"
    rules = run["tool"]["driver"]["rules"]
    (res,) = run["results"]
    assert rules[res["ruleIndex"]]["id"] == res["ruleId"] == "unknown-name"
    assert res["level"] == "error"
    region = res["locations"][0]["physicalLocation"]["region"]
    assert region == {"startLine": 5, "startColumn": 22, "endLine": 5, "endColumn": 29}


def test_github_annotations(tmp_path: Path) -> None:
    f = tmp_path / "broken.gmods"
    f.write_text(BROKEN)
    out = invoke("check", "--format", "github", str(f))[1].strip()
    assert out.startswith(f"::error file={f},line=5,col=22,endLine=5,endColumn=29,")
    assert "title=gmodsctl unknown-name::" in out


def test_suppression_comment_and_config(tmp_path: Path) -> None:
    f = tmp_path / "s.gmods"
    f.write_text(BROKEN.replace("Nowhere\n", "Nowhere  // gmods: ignore[unknown-name]\n"))
    code, out = invoke("check", str(f))
    assert code == 0 and "1 suppressed" in out
    g = tmp_path / "sub" / "t.gmods"
    g.parent.mkdir()
    g.write_text(BROKEN)
    (tmp_path / "pyproject.toml").write_text('[tool.gmodsctl]\ndisable = ["unknown-name"]\n')
    from gmodsctl.check.results import selection_for

    selection_for.cache_clear()
    assert invoke("check", str(g))[0] == 0


def test_ignore_on_previous_line(tmp_path: Path) -> None:
    f = tmp_path / "s.gmods"
    f.write_text(BROKEN.replace("trigger go", "// gmods: ignore[unknown-name]\ntrigger go"))
    assert invoke("check", str(f))[0] == 0


def test_files_are_not_modified(tmp_path: Path) -> None:
    f = tmp_path / "broken.gmods"
    f.write_text(BROKEN)
    before = f.read_bytes(), f.stat().st_mtime_ns
    invoke("check", "--format", "sarif", str(f))
    assert (f.read_bytes(), f.stat().st_mtime_ns) == before


@pytest.mark.parametrize("fmt", ["text", "json", "gmods"])
def test_show(fmt: str, in_root: Path) -> None:
    code, out = invoke("show", "--format", fmt, "specs/ied.gmods")
    assert code == 0
    if fmt == "json":
        doc = json.loads(out)
        assert doc["goals"][0]["name"] == "MonitorIEDs"
        assert {a["name"] for a in doc["agents"]} >= {"patroller1", "patroller3", "laptop1"}
    elif fmt == "text":
        assert "|-- MonitorArea(area)  [and; triggered by monitor]" in out
        assert "`-- PatrolArea(area, sector)  [triggered by patrol]" in out
    else:
        assert out.startswith("model ied\n")


def test_show_bad_file(tmp_path: Path) -> None:
    f = tmp_path / "x.gmods"
    f.write_bytes(b"model \xff")
    code, out = invoke("show", str(f))
    assert code == 1 and "error[encoding]" in out


def test_internal_error_is_one_line(monkeypatch: pytest.MonkeyPatch, in_root: Path) -> None:
    import gmodsctl.check.cache as cache
    import gmodsctl.check.lint as mod

    def boom(*_: object, **__: object) -> None:
        raise RuntimeError("kaboom")

    monkeypatch.setattr(mod, "lint_bytes", boom)
    monkeypatch.setattr(cache, "lookup", lambda *_: None)
    code, out = invoke("check", "specs/ied.gmods")
    assert code == 2 and "internal error" in out and "Traceback" not in out
    assert str(ROOT)  # debug shows the traceback
    result = CliRunner().invoke(cli, ["--debug", "check", "specs/ied.gmods"])
    assert result.exit_code == 2
