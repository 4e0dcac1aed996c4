"""Locating the shipped ``.lark`` files: ``gmodsctl/grammar`` in a wheel, ``grammar/``
at the top of a source checkout (editable installs)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

_HERE = Path(__file__).resolve().parent.parent


@cache
def grammar_text(name: str) -> str:
    for folder in (_HERE / "grammar", _HERE.parent / "grammar"):
        path = folder / name
        if path.is_file():
            return path.read_text(encoding="utf-8")
    raise FileNotFoundError(f"grammar {name} is not installed next to gmodsctl")
