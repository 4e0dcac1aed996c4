"""Every spec and every invalid model has golden text and JSON check output."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from tests.conftest import ROOT

_spec = importlib.util.spec_from_file_location("regen", ROOT / "scripts" / "regen_goldens.py")
assert _spec and _spec.loader
regen = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(regen)

CASES = regen.golden_cases()


def test_every_model_has_goldens() -> None:
    models = list((ROOT / "specs").glob("*.gmods")) + \
        list((ROOT / "tests/models/invalid").glob("*.gmods"))
    assert len(models) >= 6 + 30
    traces = list((ROOT / "examples").rglob("*.trace"))
    assert len(traces) >= 9
    assert len(CASES) == 2 * (len(models) + len(traces)) + 2 + 7


@pytest.mark.parametrize("golden,argv", CASES, ids=[c[0].split("/")[-1] for c in CASES])
def test_golden(golden: str, argv: list[str], in_root: Path) -> None:
    expected = (ROOT / golden).read_text(encoding="utf-8")
    assert regen.run(argv) == expected, "regenerate with: python scripts/regen_goldens.py"
