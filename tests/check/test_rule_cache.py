"""The language server's rule cache (gmodsctl/check/checkers.py, RuleCache): a checker is
skipped only when the fields it reads hold the previous version's very objects, so the
diagnostics are the ones a fresh check gives; DEPENDS names every field each checker
reads (recorded while it runs over every model), and a seeded gap in it is caught."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import pytest

from gmodsctl.check import checkers as C
from gmodsctl.model.spec import Model
from gmodsctl.parse import ParseFailure, parse_model
from gmodsctl.parse.gmods import IncrementalParser

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
FIELDS = {f.name for f in dataclasses.fields(Model)}


def corpus() -> list[str]:
    from lint_scale import generate  # type: ignore[import-not-found]

    out = [generate(200)]
    for p in sorted([*ROOT.glob("specs/*.gmods"), *ROOT.glob("examples/**/*.gmods"),
                     *ROOT.glob("tests/models/**/*.gmods")]):
        try:
            out.append(p.read_text(encoding="utf-8"))
        except UnicodeDecodeError:
            continue
    return out


def test_depends_names_every_field_each_checker_reads(monkeypatch: pytest.MonkeyPatch
                                                      ) -> None:
    seen: dict[str, set[str]] = {}
    current: list[str | None] = [None]
    real = Model.__getattribute__

    def record(self: Model, name: str) -> object:
        if current[0] is not None and name in FIELDS:
            seen.setdefault(current[0], set()).add(name)
        return real(self, name)

    models = 0
    for text in corpus():
        try:
            parse_model(text)
        except ParseFailure:
            continue
        models += 1
        for checker in C.CHECKERS:
            m = parse_model(text)            # fresh: no cached property answers for it
            monkeypatch.setattr(Model, "__getattribute__", record)
            current[0] = checker.__name__
            try:
                list(checker(m))
            finally:
                current[0] = None
                monkeypatch.setattr(Model, "__getattribute__", real)
    assert models > 40
    assert {c.__name__ for c in C.CHECKERS} == set(C.DEPENDS)
    for name, fields in seen.items():
        missing = fields - set(C.DEPENDS[name]) - {"name", "title", "span", "meta"}
        assert not missing, (name, missing)


BASE = """model m
goal Root and {
    goal A(k)
    goal B(k)
}
trigger go(k) : A -> B
capability c
attribute x : quality lower
role R { achieves A requires c needs x goodness = agent.x }
role S { achieves B requires c }
agent a { possesses c = 1 has x = 0.5 }
"""
EDITS = [
    BASE,
    BASE.replace("requires c }", "requires cc }"),                        # a role
    BASE,
    BASE.replace("goal B(k)", "goal B(k, j)"),                            # the tree
    BASE.replace("trigger go(k) : A -> B", "trigger go(k) : A -> B\ntrigger go(k) : A -> B"),
    BASE.replace("agent.x", "agent.y"),                                   # an expression
    BASE.replace("trigger go(k) : A -> B", "trigger go(k) : A -> B\ntrigger go(k) : A -> B"),
    BASE,
]


def run_edits(edits: list[str]) -> None:
    parser, cache = IncrementalParser(), C.RuleCache()
    for text in edits:
        fresh = C.check_model(parse_model(text))
        got = C.check_model(parser.parse(text), cache)
        assert [(d.code, d.span, d.message) for d in got] == \
            [(d.code, d.span, d.message) for d in fresh], text


def test_cached_rules_give_what_a_fresh_check_gives() -> None:
    run_edits(EDITS)
    parser, cache = IncrementalParser(), C.RuleCache()
    C.check_model(parser.parse(BASE), cache)
    C.check_model(parser.parse(EDITS[1]), cache)      # a role edit
    assert cache.reused + cache.parts.kept >= 8       # the tree's checks were not run
    assert cache.parts.rechecked <= 8                 # roles (2 here), by five parts


def test_a_gap_in_depends_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """check_precedes said to read only the goals: a precedes cycle added by an edit
    keeps the old (empty) diagnostics, and the comparison with a fresh check fails."""
    cycle = BASE + "A precedes B\nB precedes A\n"
    run_edits([BASE, cycle])
    monkeypatch.setitem(C.DEPENDS, "check_precedes", ("goals",))
    with pytest.raises(AssertionError):
        run_edits([BASE, cycle])
