"""Each invalid model fails with exactly the code its first line names; every rule code
has at least one such model; every spec passes --strict."""

from __future__ import annotations

from pathlib import Path

import pytest

from gmodsctl.check.lint import Config, lint_file
from gmodsctl.check.rules import RULES
from tests.conftest import ROOT

INVALID = sorted((ROOT / "tests/models/invalid").glob("*.gmods"))
SPECS = sorted((ROOT / "specs").glob("*.gmods"))


def expected_code(path: Path) -> str:
    first = path.read_bytes().split(b"\n", 1)[0].decode("ascii")
    assert first.startswith("// expect: "), path
    return first.removeprefix("// expect: ").strip()


@pytest.mark.parametrize("path", INVALID, ids=[p.stem for p in INVALID])
def test_invalid_model_has_exactly_its_code(path: Path) -> None:
    code = expected_code(path)
    result = lint_file(path, Config(enable=frozenset({code})))
    codes = {d.code for d in result.diagnostics}
    assert codes == {code}, [d.message for d in result.diagnostics]
    if not RULES[code].default:  # off by default: silent unless selected
        assert lint_file(path, Config()).diagnostics == []


def test_every_rule_has_an_invalid_example() -> None:
    covered = {expected_code(p) for p in INVALID}
    assert covered == set(RULES), set(RULES) ^ covered


def test_specs_are_shipped() -> None:
    names = {p.stem for p in SPECS}
    assert {"emergency", "cms", "retrieval", "ied", "search", "recon"} <= names


@pytest.mark.parametrize("path", SPECS, ids=[p.stem for p in SPECS])
def test_spec_passes_strict(path: Path) -> None:
    result = lint_file(path)
    assert result.diagnostics == []
    assert result.model is not None


FIXED = sorted((ROOT / "tests/models/fixed").glob("*.gmods"))


def test_every_invalid_model_has_a_fixed_twin() -> None:
    file_level = {"empty", "encoding", "nesting"}
    want = {p.name for p in INVALID if p.stem not in file_level}
    assert {p.name for p in FIXED} == want


@pytest.mark.parametrize("path", FIXED, ids=[p.stem for p in FIXED])
def test_fixed_model_is_clean(path: Path) -> None:
    assert lint_file(path).diagnostics == []
