"""Every JSON and JSONL output validates against its versioned schema in docs/schemas/,
on real outputs: clean and broken models, proved and violated verifications, passing and
failing runs, allocations with plans, experiment manifests."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from click.testing import CliRunner

from gmodsctl.cli import cli
from tests.conftest import ROOT

SCHEMAS = ROOT / "docs" / "schemas"


def schema(name: str) -> dict[str, Any]:
    doc: dict[str, Any] = json.loads((SCHEMAS / f"{name}.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(doc)
    return doc


def output(*args: str) -> str:
    return CliRunner().invoke(cli, list(args)).stdout


def test_every_schema_is_valid_and_named_after_its_command() -> None:
    names = sorted(p.name for p in SCHEMAS.glob("*.schema.json"))
    assert names == ["allocate.schema.json", "check.schema.json",
                     "experiment-manifest.schema.json", "run-log.schema.json",
                     "run-state.schema.json", "sarif-2.1.0-subset.schema.json",
                     "verify.schema.json"]
    for n in names:
        schema(n.removesuffix(".schema.json"))


@pytest.mark.parametrize("path", [*sorted((ROOT / "tests/models/invalid").glob("*.gmods"))[:12],
                                  ROOT / "specs"], ids=str)
def test_check_json(path: Path) -> None:
    jsonschema.validate(json.loads(output("check", "--format", "json", str(path))),
                        schema("check"))


@pytest.mark.parametrize("args", [
    ["specs/search.gmods"], ["specs/emergency.gmods", "--property", "OneAgentLost"],
    ["--semantics", "flat", "examples/errata/fig525.gmods"],
    ["specs/ied.gmods", "--property", "NoSharedSector", "--property", "DefuseReachable"],
])
def test_verify_json(args: list[str]) -> None:
    args = [str(ROOT / a) if a.endswith(".gmods") else a for a in args]
    doc = json.loads(output("verify", "--format", "json", *args))
    jsonschema.validate(doc, schema("verify"))
    assert doc["files"]


@pytest.mark.parametrize("trace", ["examples/ied/patrol-and-reassign.trace",
                                   "examples/errata/fig525.trace",
                                   "examples/emergency/script.trace"])
def test_run_log_and_state(trace: str) -> None:
    s = schema("run-log")
    lines = output("run", "--log", "jsonl", "--keep-going", str(ROOT / trace)).splitlines()
    records = [json.loads(line) for line in lines]
    for r in records:
        jsonschema.validate(r, s)
    assert records[-1]["record"] == "summary" and \
        all(r["record"] == "step" for r in records[:-1])
    state = json.loads(output("run", "--log", "none", "--state", "--format", "json",
                              "--keep-going", str(ROOT / trace)))
    jsonschema.validate(state, schema("run-state"))


@pytest.mark.parametrize("args", [["--algorithm", "lookahead", "--explain"],
                                  ["--algorithm", "greedy"], ["--without", "commander"]])
def test_allocate_json(args: list[str]) -> None:
    doc = json.loads(output("allocate", str(ROOT / "specs/emergency.gmods"), "--format",
                            "json", *args))
    jsonschema.validate(doc, schema("allocate"))
    assert all("values" in a and "spec" in a for a in doc["assignments"])
    if "lookahead" in args:
        assert doc["plan"] and any(not step["now"] for step in doc["plan"])


def test_experiment_manifest(tmp_path: Path) -> None:
    out = tmp_path / "exp"
    CliRunner().invoke(cli, ["experiment", "search", "-o", str(out)])
    doc = json.loads((out / "manifest.json").read_text())
    jsonschema.validate(doc, schema("experiment-manifest"))
    assert {o["file"] for o in doc["outputs"]} >= {"search.trace", "search.json"}
    again = tmp_path / "again"
    CliRunner().invoke(cli, ["experiment", "search", "-o", str(again)])
    first = {o["file"]: o["sha256"] for o in doc["outputs"]}
    second = {o["file"]: o["sha256"]
              for o in json.loads((again / "manifest.json").read_text())["outputs"]}
    assert first["search.json"] != "" and first["search.trace"] == second["search.trace"]
