"""The interpreter's fast corrected propagation equals the generic rule functions
(:func:`gmodsctl.semantics.rules.propagate`) on random trees and modifications."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.parse import parse_model
from gmodsctl.runtime import Engine, Refused
from tests.runtime.test_properties import MODEL, OPS, apply_random, start


@given(OPS, st.lists(st.tuples(st.integers(0, 60), st.dictionaries(
    st.sampled_from(["k1", "k2", "k3"]), st.sampled_from(["x", "y", "a"]), max_size=3),
    st.booleans()), min_size=1, max_size=5))
def test_fast_path_equals_generic_rules(ops: list[tuple[str, int, int, dict[str, str]]],
                                        mods: list[tuple[int, dict[str, str], bool]]) -> None:
    """``own``: the modification names only keys the target has, so several-key
    modifications are applied, not refused (issue 28: their branch was never reached)."""
    fast, slow = Engine(MODEL), Engine(MODEL)
    slow.fast_path = False
    for e in (fast, slow):
        start(e)
    for op in ops:
        for e in (fast, slow):
            try:
                apply_random(e, op)
            except Refused:
                pass
    assert fast.snapshot() == slow.snapshot()
    for i, values, own in mods:
        target = list(fast.instances)[i % len(fast.instances)]
        if own:
            have = fast.instances[target].values
            values = {k: v for k, v in values.items() if k in have} or \
                {k: "n" + v for k, v in have.items()}
        results: list[object] = []
        for e in (fast, slow):
            try:
                r = e.modify(target, values)
                results.append((r.changed, sorted(r.explicit), r.affected))
            except Refused as err:
                results.append(("refused", err.reason))
        assert results[0] == results[1]
        assert fast.snapshot() == slow.snapshot()


KEYS3 = ("k1", "k2", "k3")


@st.composite
def deep_models(draw: st.DrawFn) -> object:
    """A random goal tree at least 8 levels deep (a spine with side branches), several
    keys per goal, and a trigger at every depth: each goal's keys come from its parent or
    its trigger (C5.1 by soundness)."""
    from gmodsctl.parse import parse_model

    depth = draw(st.integers(8, 11))
    lines = ["model deep", "goal L0(k1, k2, k3) and {"]
    triggers: list[str] = []
    parent_keys = set(KEYS3)

    def keys_of(pool: set[str], extra: set[str]) -> list[str]:
        return [k for k in KEYS3 if k in pool | extra and draw(st.booleans())]

    closers = []
    for level in range(1, depth + 1):
        side = f"S{level}"
        trig_keys = set(draw(st.lists(st.sampled_from(KEYS3), max_size=2, unique=True)))
        sk = keys_of(parent_keys, trig_keys)
        lines.append(f"goal {side}" + (f"({', '.join(sk)})" if sk else ""))
        triggers.append(f"trigger t{level}({', '.join(sorted(trig_keys))}) : "
                        f"L{level - 1} -> {side}" if trig_keys else
                        f"trigger t{level} : L{level - 1} -> {side}")
        spine = keys_of(parent_keys, set()) or [k for k in KEYS3 if k in parent_keys][:1]
        decomp = " and {" if level < depth else ""
        lines.append(f"goal L{level}" + (f"({', '.join(spine)})" if spine else "") + decomp)
        if level < depth:
            closers.append("}")
        parent_keys = set(spine)
    lines += closers + ["}"] + triggers
    return parse_model("\n".join(lines) + "\n")


@settings(max_examples=60, deadline=None)
@given(deep_models(), st.lists(st.tuples(st.sampled_from(["event", "modify", "achieve"]),
                                         st.integers(0, 99), st.integers(0, 99),
                                         st.dictionaries(st.sampled_from(KEYS3),
                                                         st.sampled_from(["x", "y", "a"]),
                                                         max_size=3)),
                               min_size=1, max_size=20))
def test_fast_path_equals_generic_rules_on_deep_trees(
        model: object, ops: list[tuple[str, int, int, dict[str, str]]]) -> None:
    """Depth >= 8 with triggers at every depth: a fast path that skips nodes some levels
    below the modified goal, or mishandles trigger-supplied keys deep down, differs."""
    fast, slow = Engine(model), Engine(model)  # type: ignore[arg-type]
    slow.fast_path = False
    for e in (fast, slow):
        start(e)
    assert max(len(i.ancestors_or_self()) for i in fast.instances.values()) >= 9
    for kind, i, j, values in ops:
        results: list[object] = []
        for e in (fast, slow):
            insts = list(e.instances)
            target = insts[(i * 7 + j) % len(insts)] if kind != "modify" else \
                insts[i % min(len(insts), 3)]
            try:
                if kind == "event":
                    spec = e.instances[target].spec
                    trigs = e.model.triggers_from.get(spec, ())
                    if not trigs:
                        raise Refused("no trigger")
                    t = trigs[j % len(trigs)]
                    r = e.event(t.event, {k: values.get(k, "e") for k in t.keys}, target)
                elif kind == "modify":
                    r = e.modify(target, values)
                else:
                    r = e.achieve(insts[-1 - (j % len(insts))])
                results.append((r.changed, sorted(r.explicit), sorted(r.affected)))
            except Refused as err:
                results.append(("refused", err.reason))
        assert results[0] == results[1]
        assert fast.snapshot() == slow.snapshot()


@pytest.mark.slow
@settings(max_examples=400, deadline=None)
@given(deep_models(), st.lists(st.tuples(st.sampled_from(["event", "modify", "achieve"]),
                                         st.integers(0, 99), st.integers(0, 99),
                                         st.dictionaries(st.sampled_from(KEYS3),
                                                         st.sampled_from(["x", "y", "a"]),
                                                         max_size=3)),
                               min_size=1, max_size=40))
def test_fast_path_on_deep_trees_long(model: object,
                                      ops: list[tuple[str, int, int, dict[str, str]]]) -> None:
    """The deep-tree differential test with longer traces (CI's slow run)."""
    test_fast_path_equals_generic_rules_on_deep_trees.hypothesis.inner_test(model, ops)  # type: ignore[attr-defined]


# Shapes the first model lacks (issue 28): a negative trigger whose common ancestor is not
# the root, one event firing several triggers from one source (a positive and a negative
# one), a triggered goal with children, a negative trigger without keys.
SHAPES = parse_model("""model shapes
goal Root(k1) and {
    goal Area(k1, k2) and {
        goal Watch(k1, k2)
        goal Task(k1, k2, k3) and {
            goal Step(k1, k2, k3)
        }
        goal Note(k1, k2, k3)
    }
}
trigger area(k2) : Root -> Area
trigger task(k3) : Watch -> Task
trigger task(k3) : Watch -> Note
trigger clear(k3) : Watch -x Task
trigger clear(k3) : Watch -x Note
trigger reset : Watch -x Note
""")


@given(OPS, st.lists(st.tuples(st.integers(0, 60), st.dictionaries(
    st.sampled_from(["k1", "k2", "k3"]), st.sampled_from(["x", "y", "a"]), max_size=3)),
    min_size=1, max_size=5))
def test_fast_path_equals_generic_rules_on_other_shapes(
        ops: list[tuple[str, int, int, dict[str, str]]],
        mods: list[tuple[int, dict[str, str]]]) -> None:
    fast, slow = Engine(SHAPES), Engine(SHAPES)
    slow.fast_path = False
    for e in (fast, slow):
        start(e)
        e.event("area", {"k2": "a"}, "Root[1]")
    for op in ops:
        got = []
        for e in (fast, slow):
            try:
                apply_random(e, op)
                got.append("ok")
            except Refused as err:
                got.append(err.reason)
        assert got[0] == got[1]
        assert fast.snapshot() == slow.snapshot()
    for i, values in mods:
        target = list(fast.instances)[i % len(fast.instances)]
        have = fast.instances[target].values
        values = {k: v for k, v in values.items() if k in have}
        for e in (fast, slow):
            try:
                e.modify(target, values)
            except Refused:
                pass
        assert fast.snapshot() == slow.snapshot()
