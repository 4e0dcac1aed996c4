"""The property evaluator against a brute-force reference over generated states: random
traces on a model with triggered, OR and AND goals, random property bodies with nested
quantifiers (issue 28: a `forall` that skipped one instance passed every test). The
reference is written from docs/properties.md alone: every variable ranges over every
instance of its domain, final ones included, found by scanning all instances."""

from __future__ import annotations

from itertools import product
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.model import expr as E
from gmodsctl.runtime import Engine, Refused
from gmodsctl.runtime import props as P
from gmodsctl.runtime.instance import FINAL
from tests.runtime.test_properties import MODEL, OPS, apply_random

SPECS = ["Root", "Team", "Lead", "Member", "Job", "Quick", "goals", "leaves"]
STATES = ["active", "triggered", "achieved", "failed", "removed", "obviated", "live",
          "final"]


def reference(engine: Engine, x: E.Expr, env: dict[str, Any]) -> Any:
    """The meaning of a property body, by definition (no shortcut of the evaluator)."""
    def inst_state(i: Any, s: str) -> bool:
        return (i.state not in FINAL) if s == "live" else (i.state in FINAL) \
            if s == "final" else i.state.value == s
    if isinstance(x, E.Quant):
        every = list(engine.instances.values())
        dom = every if x.domain == "goals" else \
            [i for i in every if engine.model.is_leaf(i.spec)] if x.domain == "leaves" \
            else [i for i in every if i.spec == x.domain]
        vals = [reference(engine, x.body, {**env, **dict(zip(x.vars, combo, strict=True))})
                for combo in product(dom, repeat=len(x.vars))]
        return all(vals) if x.kind == "forall" else any(vals)
    if isinstance(x, E.Is):
        if isinstance(x.subject, E.Ref) and x.subject.path[0] not in env:
            name = x.subject.path[0]
            return any(inst_state(i, x.state) for i in engine.instances.values()
                       if i.spec == name)
        got = reference(engine, x.subject, env)
        return got is not None and inst_state(got, x.state)
    if isinstance(x, E.Call) and x.fn == "parent":
        i = reference(engine, x.args[0], env)
        return None if i is None else i.parent
    if isinstance(x, E.Ref):
        if len(x.path) == 1:
            return env[x.path[0]]
        i = env[x.path[0]]
        return None if i is None else i.values.get(x.path[1])
    if isinstance(x, E.Not):
        return not reference(engine, x.operand, env)
    assert isinstance(x, E.Binary)
    a, b = reference(engine, x.left, env), reference(engine, x.right, env)
    if x.op == "and":
        return bool(a) and bool(b)
    if x.op == "or":
        return bool(a) or bool(b)
    if x.op == "=>":
        return (not a) or bool(b)
    same = a is not None and b is not None and (a is b if not isinstance(a, str) else a == b)
    return same if x.op == "==" else not same


def bodies(names: tuple[str, ...] = ()) -> st.SearchStrategy[E.Expr]:
    """Property bodies over the variables in scope (quantifiers nest, two deep)."""
    atoms: list[st.SearchStrategy[E.Expr]] = [
        st.builds(E.Is, st.builds(E.Ref, st.tuples(st.sampled_from(SPECS[:6]))),
                  st.sampled_from(STATES))]
    if names:
        var = st.sampled_from(names).map(lambda n: E.Ref((n,)))
        atoms += [
            st.builds(E.Is, var, st.sampled_from(STATES)),
            st.builds(E.Is, var.map(lambda r: E.Call("parent", (r,))),
                      st.sampled_from(STATES)),
            st.builds(E.Binary, st.sampled_from(["==", "!="]),
                      st.sampled_from(names).map(lambda n: E.Ref((n, "k1"))),
                      st.sampled_from(names).map(lambda n: E.Ref((n, "k3")))),
            st.builds(E.Binary, st.sampled_from(["==", "!="]), var, var),
        ]
    leaf = st.one_of(*atoms)

    def grow(inner: st.SearchStrategy[E.Expr]) -> st.SearchStrategy[E.Expr]:
        return st.one_of(st.builds(E.Not, inner),
                         st.builds(E.Binary, st.sampled_from(["and", "or", "=>"]),
                                   inner, inner))
    body = st.recursive(leaf, grow, max_leaves=4)
    if len(names) >= 2:
        return body
    fresh = f"v{len(names)}"
    quant = st.builds(E.Quant, st.sampled_from(["forall", "exists"]),
                      st.sampled_from([(fresh,), (fresh, fresh + "b")]),
                      st.sampled_from(SPECS), st.deferred(lambda: st.just(None)))

    def with_body(q: E.Quant) -> st.SearchStrategy[E.Expr]:
        return bodies(names + q.vars).map(
            lambda b: E.Quant(q.kind, q.vars, q.domain, b))
    return st.one_of(body, quant.flatmap(with_body))


def state_after(ops: list[Any]) -> Engine:
    e = Engine(MODEL)
    e.start({"k1": "a", "k2": "b"})
    for op in ops:
        try:
            apply_random(e, op)
        except Refused:
            pass
    return e


def agree(ops: list[Any], body: E.Expr) -> None:
    e = state_after(ops)
    assert P.Evaluator(e).holds(body) == bool(reference(e, body, {})), body


@settings(max_examples=400, deadline=None)
@given(OPS, bodies())
def test_the_evaluator_is_the_reference(ops: list[Any], body: E.Expr) -> None:
    agree(ops, body)


def test_seeded_forall_that_skips_an_instance_is_caught(monkeypatch: pytest.MonkeyPatch
                                                        ) -> None:
    """The seeded bug: a quantifier's bindings skip the first instance of the domain."""
    real = P._bindings

    def skipping(env: Any, names: Any, insts: list[Any]) -> Any:
        return real(env, names, insts[1:])

    monkeypatch.setattr(P, "_bindings", skipping)
    with pytest.raises(AssertionError):
        test_the_evaluator_is_the_reference()
