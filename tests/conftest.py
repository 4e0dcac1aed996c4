from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

ROOT = Path(__file__).resolve().parent.parent


def model_texts() -> list[str]:
    """Every shipped and test model that parses (specs, tests/models, examples)."""
    from gmodsctl.parse import ParseFailure, parse_model

    out = []
    for p in sorted([*ROOT.glob("specs/*.gmods"), *ROOT.glob("tests/models/**/*.gmods"),
                     *ROOT.glob("examples/**/*.gmods")]):
        try:
            text = p.read_text(encoding="utf-8")
            parse_model(text)
        except (UnicodeDecodeError, ParseFailure):
            continue
        out.append(text)
    return out

settings.register_profile("ci", deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow], derandomize=True,
                          database=None, print_blob=True)
settings.register_profile("dev", deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture
def in_root(monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """Run with the repository root as the working directory (paths in goldens)."""
    monkeypatch.chdir(ROOT)
    yield ROOT
