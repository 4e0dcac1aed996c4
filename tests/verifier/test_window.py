"""The state windows (verifier/window.py) against the engine: every operation of the
property menu, on random walks through every shipped spec and a model of each shape,
moves every window as :func:`step` allows, and every instance created appears as
:func:`created` says, from the window of the active instance whose event made it. This
binds the relations the unbounded property proofs use to the code that runs; a rule left
out of the relation (seeded below) makes it fail."""

from __future__ import annotations

import random
from typing import Any

import pytest

from gmodsctl.model import Model
from gmodsctl.model import expr as E
from gmodsctl.model.prop import Property
from gmodsctl.parse import parse_model, parse_model_file
from gmodsctl.runtime import Refused
from gmodsctl.semantics.readings import semantics
from gmodsctl.trace import ops as T
from gmodsctl.trace.run import apply
from tests.conftest import ROOT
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


def snap(e: Any, w: W.Window, x: Any) -> dict[str, str] | None:
    insts = W.instances(w, x)
    return None if insts is None else {s: i.state.value for s, i in insts.items()}


def walk(m: Model, seed: int, steps: int, rules: dict[str, W.Window]) -> int:
    """One seeded random walk of the property menu; returns the transitions checked."""
    root = m.root
    assert root is not None
    prop = Property("walk", "possible", E.Is(E.Ref((root.name,)), "achieved"))
    search = PropertySearch(m, semantics("corrected"), prop)
    e = search.initial()
    rng = random.Random(seed)
    checked = 0
    for _ in range(steps):
        menu = list(search.menu(e))
        if not menu:
            break
        op = rng.choice(menu)
        before = {i.id: (i, {s: snap(e, w, i) for s, w in rules.items() if s == i.spec})
                  for i in e.instances.values()}
        pre_states = {i.id: i.state.value for i in e.instances.values()}
        try:
            apply(e, op)
        except Refused:
            continue
        for inst in e.instances.values():
            w = rules[inst.spec]
            post = snap(e, w, inst)
            assert post is not None, (inst.id, op)
            if inst.id in before:
                pre = before[inst.id][1][inst.spec]
                assert pre is not None
                bad = [f.__name__ for _, f in W.step(w) if not f(W.PYS, pre, post)]
                assert not bad, (m.name, op, inst.id, bad, pre, post)
            else:
                check_created(e, w, inst, op, pre_states, post)
            checked += 1
    return checked


def check_created(e: Any, w: W.Window, inst: Any, op: T.Op, pre_states: dict[str, str],
                  post: dict[str, str]) -> None:
    insts = W.instances(w, inst)
    assert insts is not None
    old = {s: pre_states[i.id] for s, i in insts.items() if s in w.pre}
    assert set(old) == set(w.pre), (inst.id, "a slot that existed was made anew")
    if isinstance(op, T.Event):
        assert pre_states[op.by] == "active"
        src = e.instances[op.by]
        ws = windows_cache[e.model.name][src.spec]
        mine = W.instances(ws, src)
        assert mine is not None
        assert all(mine[s] is insts[s] for s in w.pre if s in mine), \
            "the source's window holds the slots that existed"
    else:
        assert isinstance(op, T.Start) and not w.pre
    new = tuple(s for s in w.slots if s in w.new)
    mids = list(W.successors(w, W.created(w), old, new))
    assert any(W.allowed(W.step(w), mid, post) for mid in mids), (inst.id, op, post)


windows_cache: dict[str, dict[str, W.Window]] = {}


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.stem)
def test_every_menu_operation_moves_windows_as_the_relations_say(path: Any) -> None:
    m = parse_model_file(path)
    rules = windows_cache.setdefault(m.name, windows(m))
    n = sum(walk(m, seed, 40, rules) for seed in range(30))
    assert n > 100


def test_on_a_model_of_every_shape() -> None:
    rules = windows_cache.setdefault(SHAPES.name, windows(SHAPES))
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
    with pytest.raises(AssertionError):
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
    with pytest.raises(AssertionError):
        for seed in range(40):
            walk(SHAPES, seed, 60, rules)
