"""SARIF from `check` and `verify`: valid SARIF 2.1.0 (the subset schema in docs/schemas,
checked offline; and Microsoft's validator when it is installed), with absolute
informationUri/helpUri that lead to the documentation of each rule."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from click.testing import CliRunner

from gmodsctl.cli import cli
from gmodsctl.report.formats import artifact_uri, rule_anchor

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "docs/schemas/sarif-2.1.0-subset.schema.json").read_text())


def _sarif(*args: str) -> dict[str, Any]:
    r = CliRunner().invoke(cli, [*args, "--format", "sarif"],
                           env={"GMODSCTL_DOCS_URL": ""})
    assert r.exit_code in (0, 1), r.output
    doc: dict[str, Any] = json.loads(r.output)
    return doc


def _anchors(md: Path) -> set[str]:
    return {rule_anchor(m) for m in re.findall(r"^## (.+)$", md.read_text(), re.M)}


@pytest.fixture
def spaced(tmp_path: Path) -> Path:
    """A model with a space in its path and a diagnostic in it."""
    d = tmp_path / "my models"
    d.mkdir()
    f = d / "bad one.gmods"
    f.write_text("model m\ngoal A\nrole R { achieves Aa }\n")
    return f


def test_check_sarif_is_valid_and_documented(spaced: Path) -> None:
    doc = _sarif("check", str(ROOT / "tests/models/invalid"), str(spaced), "specs")
    jsonschema.validate(doc, SCHEMA)
    driver = doc["runs"][0]["tool"]["driver"]
    assert driver["informationUri"].startswith("https://")
    anchors = _anchors(ROOT / "docs/rules.md")
    assert len(driver["rules"]) > 10
    for rule in driver["rules"]:
        base, _, anchor = rule["helpUri"].partition("#")
        assert base == driver["informationUri"] + "/rules.md"
        assert anchor in anchors, rule["id"]
    uris = {r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"]
            for r in doc["runs"][0]["results"]}
    assert spaced.as_uri() in uris and " " not in "".join(uris)
    for r in doc["runs"][0]["results"]:
        reg = r["locations"][0]["physicalLocation"].get("region")
        if reg:
            assert (reg["endLine"], reg["endColumn"]) >= (reg["startLine"], reg["startColumn"])


def test_verify_sarif_is_valid(tmp_path: Path) -> None:
    f = tmp_path / "p.gmods"
    f.write_text("model m\ngoal A(k) and {\n    goal B(k)\n}\nrole R { achieves B }\n"
                 "agent a\nproperty NoB : never B is active\n")
    doc = _sarif("verify", str(f))
    jsonschema.validate(doc, SCHEMA)
    [rule] = doc["runs"][0]["tool"]["driver"]["rules"]
    assert rule["id"] == "property/NoB" and rule["helpUri"].endswith("/properties.md")
    [res] = doc["runs"][0]["results"]
    assert res["locations"][0]["physicalLocation"]["region"]["startLine"] == 7


def test_the_schema_refuses_what_sarif_refuses() -> None:
    doc = _sarif("check", str(ROOT / "tests/models/invalid"))
    bad = json.loads(json.dumps(doc))
    bad["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["region"][
        "startLine"] = 0
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA)
    bad = json.loads(json.dumps(doc))
    bad["runs"][0]["tool"]["driver"]["informationUri"] = "docs/index.html"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA)
    bad = json.loads(json.dumps(doc))
    bad["runs"][0]["results"][0]["severity"] = "error"  # not a SARIF property
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA)


def test_artifact_uris() -> None:
    assert artifact_uri("specs/ied.gmods") == "specs/ied.gmods"
    assert artifact_uri("my models/a b.gmods") == "my%20models/a%20b.gmods"
    assert artifact_uri("/abs/x.gmods") == "file:///abs/x.gmods"
    assert artifact_uri("C:\\work\\x.gmods") == "file:///C:/work/x.gmods"
    assert artifact_uri("sub\\x.gmods") == "sub/x.gmods"


@pytest.mark.skipif(not os.environ.get("GMODSCTL_SARIF_MULTITOOL"),
                    reason="set GMODSCTL_SARIF_MULTITOOL to Microsoft's Sarif.Multitool")
def test_microsoft_validator_accepts_it(tmp_path: Path, spaced: Path) -> None:
    tool = os.environ["GMODSCTL_SARIF_MULTITOOL"]
    assert shutil.which(tool) or Path(tool).is_file()
    log = tmp_path / "check.sarif"
    log.write_text(json.dumps(_sarif("check", str(ROOT / "tests/models/invalid"),
                                     str(spaced))))
    out = tmp_path / "validation.sarif"
    subprocess.run([tool, "validate", str(log), "-o", str(out)], check=True, timeout=300,
                   capture_output=True)
    found = json.loads(out.read_text())["runs"][0]["results"]
    assert [r for r in found if r.get("level", "warning") == "error"] == []
