"""The checkers' parts re-run on the delta between versions (gmodsctl/check/incremental.py)
give exactly what a fresh check of each version gives: the same diagnostics, messages,
hints, fixes and order, over random edit sequences of every shipped and test model. Seeded
gaps in what a part says it reads are caught; an edit re-checks only what it touches."""

from __future__ import annotations

import dataclasses
import re
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gmodsctl.check import checkers as C
from gmodsctl.check import names, spec
from gmodsctl.check.incremental import Each
from gmodsctl.parse import ParseFailure, parse_model
from gmodsctl.parse.gmods import IncrementalParser
from gmodsctl.report.diagnostics import Diagnostic
from tests.conftest import model_texts

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))


def _corpus() -> list[str]:
    from lint_scale import generate  # type: ignore[import-not-found]

    return [generate(60), *model_texts()]


CORPUS = _corpus()
WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _seen(ds: list[Diagnostic]) -> list[tuple[Any, ...]]:
    return [(d.code, d.severity, d.span, d.message, d.hint,
             [(f.title, f.edits) for f in d.fixes]) for d in ds]


def _compare(texts: list[str]) -> None:
    parser, cache = IncrementalParser(), C.RuleCache()
    for text in texts:
        try:
            fresh = C.check_model(parse_model(text))
        except ParseFailure:
            continue
        got = C.check_model(parser.parse(text), cache)
        assert _seen(got) == _seen(fresh), text


def _edit(text: str, pos: int, kind: int, pick: int) -> str:
    """One edit of the kinds an editor makes: a name replaced by another of the model's
    (or a misspelling), a line deleted, duplicated or moved, a key added or dropped, a
    number changed, a blank line added or taken away (the declarations below move)."""
    words: list[str] = sorted(set(WORD.findall(text)))
    spots = list(WORD.finditer(text))
    lines = text.split("\n")
    i = pos % len(lines)
    if kind == 0 and spots:
        w = spots[pos % len(spots)]
        new: str = words[pick % len(words)]
        return text[:w.start()] + new + text[w.end():]
    if kind == 1 and spots:
        w = spots[pos % len(spots)]
        return text[:w.start()] + w.group()[::-1] + text[w.end():]   # a misspelling
    if kind == 2:
        del lines[i]
    elif kind == 3:
        lines.insert(i, lines[i])
    elif kind == 4:
        j = pick % len(lines)
        lines.insert(j, lines.pop(i))
    elif kind == 5:
        lines[i] = lines[i].replace(")", ", zz)", 1)
    elif kind == 6:
        lines[i] = re.sub(r"\(([A-Za-z_]\w*), ", "(", lines[i], count=1)
    elif kind == 7:
        lines[i] = re.sub(r"\d+(\.\d+)?", str(pick % 7), lines[i], count=1)
    elif kind == 8:                    # Enter: every later declaration moves a line down
        lines.insert(i, "")
    elif kind == 9 and len(lines) > 2 and not lines[1].strip():
        del lines[1]                   # and back up
    return "\n".join(lines)


EDITS = st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 9), st.integers(0, 10**6)),
                 min_size=1, max_size=6)


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(range(len(CORPUS))), EDITS)
def test_parts_on_the_delta_give_a_fresh_check(which: int,
                                               edits: list[tuple[int, int, int]]) -> None:
    texts = [CORPUS[which]]
    for pos, kind, pick in edits:
        texts.append(_edit(texts[-1], pos, kind, pick))
    texts.append(CORPUS[which])           # and back: every diagnostic goes away again
    _compare(texts)


def test_every_corpus_model_and_back() -> None:
    """Each model after an empty one of the same name, then each after the previous."""
    _compare(CORPUS)
    _compare(list(reversed(CORPUS)))


BASE = """model m
goal Root(k) and {
    goal A(k)
    goal B(k)
}
trigger go : A -> B
capability c
attribute x : quality lower
role R { achieves A requires c needs x goodness = agent.x }
agent a { possesses c = 1 has x = 0.5 }
"""


def _seeded(monkeypatch: pytest.MonkeyPatch, checker: str, index: int, module: Any,
            attr: str, **change: Any) -> None:
    parts = list(C.PARTS[checker])
    parts[index] = dataclasses.replace(parts[index], **change)
    monkeypatch.setitem(C.PARTS, checker, tuple(parts))
    monkeypatch.setattr(module, attr, tuple(parts))


def test_a_trigger_that_does_not_read_its_targets_parent_is_caught(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """B takes key k from its parent; dropping k from Root leaves trigger go without a
    source (C5.1). A part that read only the target would keep the old, empty answer."""
    edited = BASE.replace("goal Root(k) and {", "goal Root and {")
    _compare([BASE, edited])
    assert any(d.code == "C5.1" for d in C.check_model(parse_model(edited)))
    part = C.PARTS["check_params"][0]
    assert isinstance(part, Each) and part.field == "triggers"
    _seeded(monkeypatch, "check_params", 0, spec, "PARAMS",
            dependents=lambda m, k: m.triggers_into.get(k[1], ()) if k[0] == "goal" else ())
    with pytest.raises(AssertionError):
        _compare([BASE, edited])


def test_a_role_that_does_not_read_the_capability_names_is_caught(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Renaming the capability makes R's `requires c` unknown; R's line is unchanged."""
    edited = BASE.replace("capability c", "capability d")
    _compare([BASE, edited])
    part = C.PARTS["check_names"][7]
    assert isinstance(part, Each) and part.field == "roles"
    _seeded(monkeypatch, "check_names", 7, names, "PARTS",
            reads=lambda m, r: tuple(("goal", g) for g in r.achieves))
    with pytest.raises(AssertionError):
        _compare([BASE, edited])


def test_an_edit_rechecks_what_it_touches() -> None:
    """On a 2,000-goal model: a role edit re-checks that role (once per part over roles)
    and the ten goals it achieved or achieves (no-role), a leaf's parameter edit that goal
    and what reads it, not the model."""
    from lint_scale import generate

    text = generate(2000)
    parser, cache = IncrementalParser(), C.RuleCache()
    C.check_model(parser.parse(text), cache)
    role = text.replace("achieves Lead0", "achieves Laed0")
    got = C.check_model(parser.parse(role), cache)
    assert [d.code for d in got] == ["unknown-name", "no-role"]
    assert cache.parts.rechecked <= 5 + 10
    tree = text.replace("goal Task0_1(mission, spot)", "goal Task0_1(mission, spott)")
    got = C.check_model(parser.parse(tree), cache)
    assert _seen(got) == _seen(C.check_model(parse_model(tree)))
    assert 0 < cache.parts.rechecked <= 30


def test_dependents_name_every_item_that_reads_a_key() -> None:
    """A part that looks its dependents up (fields of thousands) must find every item
    whose reads hold the key, in every corpus model and its edits."""
    from gmodsctl.check.incremental import POOLS

    texts = list(CORPUS)
    texts += [_edit(t, i * 7919, kind, i) for i, t in enumerate(CORPUS) for kind in range(8)]
    checked = 0
    for text in texts:
        try:
            m = parse_model(text)
        except ParseFailure:
            continue
        for parts in C.PARTS.values():
            for p in parts:
                if not isinstance(p, Each) or p.dependents is None:
                    continue
                for x in getattr(m, p.field):
                    for k in p.reads(m, x):
                        assert k[0] != "pool" or k[1] in POOLS
                        assert any(y is x for y in p.dependents(m, k)), (p.field, x, k)
                        checked += 1
    assert checked > 1000


def test_a_dependents_gap_is_caught_by_the_binding() -> None:
    """The binding above fails for dependents that forget the parent relation."""
    part = C.PARTS["check_params"][0]
    assert isinstance(part, Each)
    m = parse_model(BASE)
    gap = dataclasses.replace(
        part, dependents=lambda m, k: m.triggers_into.get(k[1], ()) if k[0] == "goal" else ())
    misses = [(t, k) for t in m.triggers for k in gap.reads(m, t)
              if not any(y is t for y in gap.dependents(m, k))]  # type: ignore[misc]
    assert misses
