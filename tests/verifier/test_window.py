"""The state windows (verifier/window.py) against the engine: every operation of the
property menu, on random walks through every shipped spec and a model of each shape,
moves every window as :func:`step` allows, and every instance created appears as
:func:`created` says, from the window of the active instance whose event made it. This
binds the relations the unbounded property proofs use to the code that runs; a rule left
out of the relation (seeded below) makes it fail."""

from __future__ import annotations

from typing import Any

import pytest

from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.semantics.readings import semantics
from tests.conftest import ROOT
from verifier import conformance as C
from verifier import window as W
from verifier.props import PropertySearch

SHAPES = parse_model("""
model shapes
goal Root(k) and {
    goal Intake(k)
    goal Work(k) or {
        goal Plan(k) and { goal Draft(k) goal Review(k) }
        goal Task(k, j) and { goal Step(k, j) goal Check(k, j) }
        goal Shortcut(k)
    }
    goal Close(k) and { goal Report(k) }
}
trigger task(j) : Draft -> Task
trigger cancel(j) : Review -x Task
trigger skip : Intake -x Shortcut
Review precedes Step
Intake precedes Close
Check precedes Report
property P : possible Root is achieved
""")

MODELS = [*sorted((ROOT / "specs").glob("*.gmods")),
          ROOT / "examples/precedes/precedes.gmods",
          ROOT / "examples/precedes/declaration-order.gmods",
          ROOT / "examples/or-goals/or.gmods"]


def windows(m: Model) -> dict[str, W.Window]:
    """Each spec goal's window with as many companions as fit (the widest relation)."""
    out = {}
    for g in m.goals:
        ch = W.chain(m, g.name)
        extra = frozenset(s.name for s in m.goals if W.home(m, ch, s.name) is not None)
        try:
            out[g.name] = W.build(m, g.name, extra)
        except W.Unsupported:
            out[g.name] = W.build(m, g.name)
    return out


def walk(m: Model, seed: int, steps: int, rules: dict[str, W.Window]) -> int:
    root = m.root
    assert root is not None
    prop = Property("walk", "possible", E.Is(E.Ref((root.name,)), "achieved"))
    return C.walk(PropertySearch(m, semantics("corrected"), prop), rules, seed, steps)


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.stem)
def test_every_menu_operation_moves_windows_as_the_relations_say(path: Any) -> None:
    m = parse_model_file(path)
    rules = windows(m)
    n = sum(walk(m, seed, 40, rules) for seed in range(30))
    assert n > 100


def test_on_a_model_of_every_shape() -> None:
    rules = windows(SHAPES)
    n = sum(walk(SHAPES, seed, 60, rules) for seed in range(40))
    assert n > 2000


def test_a_relation_without_removal_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """A seeded bug: the step forgets negative triggers (removal of a target)."""
    real = W.build

    def no_removal(*a: Any, **k: Any) -> W.Window:
        w = real(*a, **k)
        w.removable = {s: False for s in w.removable}
        return w
    monkeypatch.setattr(W, "build", no_removal)
    rules = windows(SHAPES)
    with pytest.raises(C.Nonconformance):
        for seed in range(40):
            walk(SHAPES, seed, 60, rules)


def test_a_relation_without_the_cascade_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """A seeded bug: the step lets an instance stay live under a goal that became final."""
    real = W._slot_step

    def no_cascade(w: W.Window, s: str) -> Any:
        for vs, f in real(w, s):
            if f.__name__ not in ("cascade", "obviated"):
                yield vs, f
        yield (s,), lambda a, pre, post: a.implies(
            a.in_(post[s], frozenset({"obviated"})), a.lit(False))
    monkeypatch.setattr(W, "_slot_step", no_cascade)
    rules = windows(SHAPES)
    with pytest.raises(C.Nonconformance):
        for seed in range(40):
            walk(SHAPES, seed, 60, rules)
