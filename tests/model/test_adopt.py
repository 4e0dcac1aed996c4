"""``Model.adopt`` takes an older model's cached indexes only when their inputs are the
very same objects: _DERIVED must name every cached index and every field each reads."""

from __future__ import annotations

import dataclasses
from functools import cached_property
from pathlib import Path

import pytest

from gmodsctl.model.spec import _DERIVED, Model
from gmodsctl.parse import parse_model
from gmodsctl.parse.gmods import IncrementalParser

ROOT = Path(__file__).resolve().parents[2]
FIELDS = {f.name for f in dataclasses.fields(Model)}
NOT_ADOPTED = {"tree"}        # the networkx graph: built on demand by the verifier only


def test_derived_names_every_cached_index() -> None:
    cached = {n for n, v in vars(Model).items() if isinstance(v, cached_property)}
    assert cached - NOT_ADOPTED == {p for p, _ in _DERIVED}


def test_derived_names_the_fields_each_index_reads(monkeypatch: pytest.MonkeyPatch) -> None:
    real = Model.__getattribute__
    for path in sorted(ROOT.glob("specs/*.gmods")):
        text = path.read_text()
        for prop, fields in _DERIVED:
            m = parse_model(text)
            seen: set[str] = set()

            def record(self: Model, name: str, seen: set[str] = seen) -> object:
                if name in FIELDS:
                    seen.add(name)
                return real(self, name)

            monkeypatch.setattr(Model, "__getattribute__", record)
            try:
                getattr(m, prop)
            finally:
                monkeypatch.setattr(Model, "__getattribute__", real)
            assert seen <= set(fields), (prop, seen - set(fields))


def test_an_edit_keeps_the_indexes_of_what_it_did_not_touch() -> None:
    text = (ROOT / "specs" / "ied.gmods").read_text()
    parser = IncrementalParser()
    before = parser.parse(text)
    to, roles = before.triggers_to, before.role_index
    line = next(ln for ln in text.splitlines() if ln.startswith("role "))
    after = parser.parse(text.replace(line, line + " "))
    assert after.triggers_to is to               # the triggers are the same objects
    assert after.role_index is not roles         # a role changed: rebuilt
    assert after.role_index == parse_model(text).role_index
