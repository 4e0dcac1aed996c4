"""Does the engine that runs move state windows as the window relations say? (issue 23)

The window proofs (verifier/stateproof.py) reason with :func:`verifier.window.step` and
:func:`verifier.window.created`. This module walks the property search's menu on the
interpreter itself - seeded random walks, so the same seed gives the same walks - and
checks every transition of every window of the anchors a proof used: an operation moves
an existing window only as ``step`` allows, and a new instance appears as ``created``
says, from the window of the active instance whose event made it. ``verify`` runs it
beside every window proof (an engine change that breaks a relation demotes the proof);
``tests/verifier/test_window.py`` runs it widely on every spec and shape.
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Mapping
from typing import Any

from gmodsctl.model import Model
from gmodsctl.runtime import Refused
from gmodsctl.trace import ops as T
from gmodsctl.trace.run import apply
from verifier import window as W


class Nonconformance(AssertionError):
    """A transition the relations do not allow (what, where)."""


def snap(w: W.Window, x: Any) -> dict[str, str] | None:
    insts = W.instances(w, x)
    return None if insts is None else {s: i.state.value for s, i in insts.items()}


def walk(search: Any, rules: Mapping[str, W.Window], seed: int, steps: int,
         sources: Mapping[str, W.Window] | None = None) -> int:
    """One seeded random walk of the menu of ``search`` (a PropertySearch: its menu and
    initial state); raises Nonconformance at the first transition the relations do not
    allow, else returns the transitions checked. ``rules``: spec -> the window checked for
    its instances; ``sources``: the windows of the spec goals whose events create them
    (default: ``rules``)."""
    srcs = rules if sources is None else sources
    e = search.initial()
    rng = random.Random(seed)
    checked = 0
    for _ in range(steps):
        menu = list(search.menu(e))
        if not menu:
            break
        op = rng.choice(menu)
        before = {i.id: snap(rules[i.spec], i) for i in e.instances.values()
                  if i.spec in rules}
        pre_states = {i.id: i.state.value for i in e.instances.values()}
        try:
            apply(e, op)
        except Refused:
            continue
        for inst in e.instances.values():
            w = rules.get(inst.spec)
            if w is None:
                continue
            post = snap(w, inst)
            if post is None:
                raise Nonconformance(f"{inst.id} after `{op}`: its window is incomplete")
            if inst.id in before:
                pre = before[inst.id]
                if pre is None:
                    raise Nonconformance(f"{inst.id} before `{op}`: incomplete window")
                bad = [f.__name__ for _, f in W.step(w) if not f(W.PYS, pre, post)]
                if bad:
                    raise Nonconformance(f"`{op}` moved the window of {inst.id} from {pre} "
                                         f"to {post}, which {', '.join(bad)} forbids")
            else:
                _created(e, w, inst, op, pre_states, post, srcs)
            checked += 1
    return checked


def _created(e: Any, w: W.Window, inst: Any, op: T.Op, pre_states: dict[str, str],
             post: dict[str, str], sources: Mapping[str, W.Window]) -> None:
    insts = W.instances(w, inst)
    assert insts is not None
    old = {s: pre_states[i.id] for s, i in insts.items() if s in w.pre and i.id in pre_states}
    if set(old) != set(w.pre):
        raise Nonconformance(f"`{op}` made {inst.id} with a slot that should have existed")
    if isinstance(op, T.Event):
        if pre_states.get(op.by) != "active":
            raise Nonconformance(f"`{op}` created {inst.id} from a source that was not active")
        src = e.instances[op.by]
        ws = sources.get(src.spec)
        if ws is not None:
            mine = W.instances(ws, src)
            if mine is None or any(s in mine and mine[s] is not insts[s] for s in w.pre):
                raise Nonconformance(f"`{op}` created {inst.id} outside its source's window")
    elif not (isinstance(op, T.Start) and not w.pre):
        raise Nonconformance(f"`{op}` created {inst.id}, which only events and start do")
    new = tuple(s for s in w.slots if s in w.new)
    mids = list(W.successors(w, W.created(w), old, new))
    if not any(W.allowed(W.step(w), mid, post) for mid in mids):
        raise Nonconformance(f"`{op}` created {inst.id} as {post}, which the creation "
                             "relation does not allow")


def check(m: Model, windows: Iterable[W.Window], search: Any, walks: int = 20,
          steps: int = 40, seed: int = 0) -> tuple[int, str | None]:
    """(transitions checked, the first nonconformance or None)."""
    rules = {w.anchor: w for w in windows}
    n = 0
    for k in range(walks):
        try:
            n += walk(search, rules, seed + k, steps)
        except Nonconformance as why:
            return n, str(why)
    return n, None


__all__ = ["Nonconformance", "check", "snap", "walk"]
