"""One expression semantics (issue 14): the scalar and the vectorised evaluators agree on
every expression of the language and every environment - the same value, or the same
kind of error - because the vectorised one is lazy exactly where the scalar one is.
Seeded bugs (an eager `if`, an eager `and`, numpy's pow) make the property fail."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gmodsctl.czm import vector as V
from gmodsctl.czm.scalar import Env, EvalError, GoalView, evaluate
from gmodsctl.model import expr as E
from gmodsctl.parse import parse_model

MODEL = parse_model("""model sem
goal G(k, d : number in [-8, 8])
attribute x, y, z : unbounded
table T = { "a": 1, "b": 0, "c": -2 }
table U = { 1: "a", 2: "b" }
""")
SMALL = [0.0, 1.0, -1.0, 0.5, 2.0, -8.0, 3.0]
KEYS = ["a", "b", "c", "d", "1", "0.5", "-2", "1e999", "abc", ""]


def numbers(depth: int) -> st.SearchStrategy[E.Expr]:
    leaf = st.one_of(st.sampled_from(SMALL + [1 / 3]).map(E.Num),
                     st.sampled_from(["x", "y", "z"]).map(lambda a: E.Ref(("agent", a))),
                     st.just(E.Call("num", (E.Ref(("goal", "k")),))),
                     st.just(E.Ref(("goal", "d"))),    # a typed key (issue 26): x's value
                     st.just(E.Index("T", E.Ref(("goal", "k")))),
                     st.just(E.Default(E.Index("T", E.Ref(("goal", "k"))), E.Num(9.0))),
                     st.tuples(st.sampled_from(["x", "y", "z"]),
                               st.sampled_from(SMALL + [1 / 3])).map(
                         lambda t: E.Call("pow", (E.Ref(("agent", t[0])), E.Num(t[1])))))
    if depth == 0:
        return leaf
    n, b = numbers(depth - 1), booleans(depth - 1)
    return st.one_of(
        leaf,
        st.tuples(st.sampled_from(["+", "-", "*", "/"]), n, n).map(lambda t: E.Binary(*t)),
        n.map(E.Neg),
        st.tuples(b, n, n).map(lambda t: E.If(*t)),
        st.tuples(st.sampled_from(["min", "max"]), st.lists(n, min_size=1, max_size=3)).map(
            lambda t: E.Call(t[0], tuple(t[1]))),
        st.tuples(st.sampled_from(["abs", "sqrt"]), n).map(lambda t: E.Call(t[0], (t[1],))),
        st.tuples(n, n).map(lambda t: E.Call("pow", t)),
        st.tuples(n, n).map(lambda t: E.Let((("v", t[0]),), E.Binary("+", E.Ref(("v",)),
                                                                         t[1]))),
        st.tuples(n, n).map(lambda t: E.Default(t[0], t[1])),
    )


def booleans(depth: int) -> st.SearchStrategy[E.Expr]:
    n = numbers(depth)
    leaf = st.one_of(
        st.tuples(st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), n, n).map(
            lambda t: E.Binary(*t)),
        st.sampled_from(KEYS).map(lambda s: E.Binary("==", E.Ref(("goal", "k")), E.Str(s))),
        st.just(E.Binary("==", E.Index("U", E.Ref(("agent", "x"))), E.Str("a"))),
        # guards, as real goodness expressions write them: the right side is partial
        st.tuples(st.sampled_from(["and", "or"]), st.sampled_from(["x", "y", "z"]), n).map(
            lambda t: E.Binary(t[0], E.Binary("!=" if t[0] == "and" else "==",
                                              E.Ref(("agent", t[1])), E.Num(0.0)),
                               E.Binary(">", E.Binary("/", t[2], E.Ref(("agent", t[1]))),
                                        E.Num(0.0)))))
    if depth == 0:
        return leaf
    b = booleans(depth - 1)
    return st.one_of(leaf, st.tuples(st.sampled_from(["and", "or"]), b, b).map(
        lambda t: E.Binary(*t)), b.map(E.Not), st.tuples(b, b, b).map(lambda t: E.If(*t)))


ENVS = st.lists(st.tuples(st.sampled_from(SMALL), st.sampled_from(SMALL),
                          st.sampled_from(SMALL), st.sampled_from(KEYS)),
                min_size=1, max_size=6)


def kind(err: Exception) -> str:
    """The kind of an error: its class and its message up to the first detail."""
    text = str(err)
    for stop in ("(", ":", " {", " '"):
        if stop in text:
            text = text.split(stop)[0]
    return f"{type(err).__name__}:{text.strip()}"


def scalar(e: E.Expr, x: float, y: float, z: float, k: str) -> Any:
    env = Env(MODEL, {"x": x, "y": y, "z": z}, GoalView("G", {"k": k, "d": repr(x)}), {}, [])
    try:
        return ("value", evaluate(e, env))
    except EvalError as err:
        return ("error", kind(err))


def vector(e: E.Expr, rows: list[tuple[float, float, float, str]]) -> Any:
    n = len(rows)
    env = V.VecEnv(MODEL, n, agent={a: np.asarray([r[i] for r in rows], dtype=float)
                                    for i, a in enumerate("xyz")},
                   goal={"k": np.asarray([r[3] for r in rows], dtype=object),
                         "d": np.concatenate([V._goal_arr(MODEL, "G", "d", repr(r[0]), 1)
                                              for r in rows])},
                   spec=np.full(n, "G", dtype=object))
    try:
        return ("value", list(np.asarray(V.evaluate_vec(e, env)).tolist()))
    except EvalError as err:
        return ("error", kind(err))


def same(a: Any, b: Any) -> bool:
    if isinstance(a, float | int) and isinstance(b, float | int) and \
            not isinstance(a, bool) and not isinstance(b, bool):
        return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-9,
                                                                   abs_tol=1e-12)
    return bool(a == b)


def agree(e: E.Expr, rows: list[tuple[float, float, float, str]]) -> None:
    each = [scalar(e, *r) for r in rows]
    # element by element: value or error kind, exactly
    for r, want in zip(rows, each, strict=True):
        got = vector(e, [r])
        if want[0] == "value":
            assert got[0] == "value" and same(got[1][0], want[1]), (e, r, want, got)
        else:
            assert got == want, (e, r, want, got)
    # all at once: raises iff some element does (one of their errors), else every value
    whole = vector(e, rows)
    errors = {w[1] for w in each if w[0] == "error"}
    if errors:
        assert whole[0] == "error" and whole[1] in errors, (e, rows, each, whole)
    else:
        assert whole[0] == "value" and all(same(g, w[1]) for g, w in
                                           zip(whole[1], each, strict=True)), (e, rows)


PROPERTY = settings(max_examples=300, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(st.one_of(numbers(3), booleans(2)), ENVS)
def test_scalar_equals_vectorised(e: E.Expr, rows: list[tuple[float, float, float, str]]
                                  ) -> None:
    agree(e, rows)


# ---- shapes: an environment that broadcasts is the flat one ----------------------------------
def grid(e: E.Expr, keys: list[str], agents: list[tuple[float, float, float]]) -> Any:
    """``e`` over a (keys, agents) shape: goal keys per row, attributes per column (as the
    CMS runs give them), flattened in row order."""
    shape = (len(keys), len(agents))
    col = {a: np.asarray([r[i] for r in agents], dtype=float)[None, :]
           for i, a in enumerate("xyz")}
    d = np.concatenate([V._goal_arr(MODEL, "G", "d", repr(r[0]), 1) for r in agents])
    env = V.VecEnv(MODEL, shape, agent=col,
                   goal={"k": np.asarray(keys, dtype=object)[:, None], "d": d[None, :]},
                   spec=np.full(1, "G", dtype=object))
    try:
        out = np.broadcast_to(np.asarray(V.evaluate_vec(e, env)), shape)
        return ("value", out.ravel().tolist())
    except EvalError as err:
        return ("error", kind(err))


def agree_on_grid(e: E.Expr, keys: list[str], agents: list[tuple[float, float, float]]
                  ) -> None:
    rows = [(x, y, z, k) for k in keys for x, y, z in agents]
    flat, each = vector(e, rows), [scalar(e, *r) for r in rows]
    got = grid(e, keys, agents)
    if flat[0] == "error":
        assert got[0] == "error" and got[1] in {w[1] for w in each if w[0] == "error"}, \
            (e, keys, agents, flat, got)
    else:
        assert got[0] == "value" and all(same(g, w) for g, w in
                                         zip(got[1], flat[1], strict=True)), (e, flat, got)


@PROPERTY
@given(st.one_of(numbers(3), booleans(2)),
       st.lists(st.sampled_from(KEYS), min_size=1, max_size=3),
       st.lists(st.tuples(st.sampled_from(SMALL), st.sampled_from(SMALL),
                          st.sampled_from(SMALL)), min_size=1, max_size=3))
def test_broadcast_shape_equals_flat(e: E.Expr, keys: list[str],
                                     agents: list[tuple[float, float, float]]) -> None:
    agree_on_grid(e, keys, agents)


def test_seeded_bug_a_lookup_blind_to_broadcast_liveness(monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    """A lookup that asks only its own (smaller) array whether a key is missing, instead of
    every live element it stands for, makes the grid disagree with the flat evaluation."""
    real = V._lookup

    def blind(env: V.VecEnv, table: str, key: Any, default: Any, live: Any) -> Any:
        keys = np.asarray(key)
        small = np.ones(keys.shape, dtype=bool) if live.shape != keys.shape else live
        if live.shape != keys.shape:
            small = live.reshape(-1)[: keys.size].reshape(keys.shape)
        return real(env, table, key, default, small)

    monkeypatch.setattr(V, "_lookup", blind)
    probe = E.If(E.Binary("==", E.Ref(("agent", "x")), E.Num(1.0)),
                 E.Index("T", E.Ref(("goal", "k"))), E.Num(0.0))
    agree_on_grid(probe, ["a"], [(1.0, 0.0, 0.0), (0.0, 0.0, 0.0)])   # no error either way
    with pytest.raises(AssertionError):   # key 'd' is missing only where x == 1 (column 2)
        agree_on_grid(probe, ["d"], [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)])


# ---- seeded bugs ---------------------------------------------------------------------------
@pytest.mark.parametrize("bug", ["eager-if", "eager-and", "numpy-pow"])
def test_seeded_bugs_break_the_property(bug: str, monkeypatch: pytest.MonkeyPatch) -> None:
    real = V.evaluate_vec
    probe: E.Expr
    if bug == "eager-if":
        def ev(e: E.Expr, env: V.VecEnv, live: Any = None) -> Any:
            if isinstance(e, E.If):
                c = np.asarray(ev(e.cond, env, live)).astype(bool)
                return np.where(c, ev(e.then, env, live), ev(e.orelse, env, live))
            return real(e, env, live)
        monkeypatch.setattr(V, "evaluate_vec", ev)
        probe = E.If(E.Binary(">", E.Ref(("agent", "x")), E.Num(0.0)),
                     E.Binary("/", E.Num(1.0), E.Ref(("agent", "x"))), E.Num(0.0))
    elif bug == "eager-and":
        def ev2(e: E.Expr, env: V.VecEnv, live: Any = None) -> Any:
            if isinstance(e, E.Binary) and e.op == "and":
                return np.asarray(ev2(e.left, env, live)).astype(bool) & \
                    np.asarray(ev2(e.right, env, live)).astype(bool)
            return real(e, env, live)
        monkeypatch.setattr(V, "evaluate_vec", ev2)
        probe = E.Binary("and", E.Binary("!=", E.Ref(("agent", "x")), E.Num(0.0)),
                         E.Binary(">", E.Binary("/", E.Num(1.0), E.Ref(("agent", "x"))),
                                  E.Num(0.0)))
    else:
        def numpy_pow(fn: str, xs: list[Any], live: Any) -> Any:
            if fn == "pow":
                with np.errstate(all="ignore"):
                    return np.power(np.asarray(xs[0], float), np.asarray(xs[1], float))
            return real_call(fn, xs, live)
        real_call = V._call
        monkeypatch.setattr(V, "_call", numpy_pow)
        probe = E.Call("pow", (E.Ref(("agent", "x")), E.Num(-1.0)))
    # the known counterexample, and the random property itself, both fail
    with pytest.raises(AssertionError):
        agree(probe, [(0.0, 1.0, 1.0, "a"), (1.0, 1.0, 1.0, "a")])
    with pytest.raises((AssertionError, ExceptionGroup)) as info:
        test_scalar_equals_vectorised()
    err = info.value
    leaves = list(err.exceptions) if isinstance(err, ExceptionGroup) else [err]
    assert all(isinstance(x, AssertionError) for x in leaves), leaves


@pytest.mark.slow
@settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(numbers(4), booleans(3)), ENVS)
def test_scalar_equals_vectorised_deep(e: E.Expr,
                                       rows: list[tuple[float, float, float, str]]) -> None:
    """The same property, ten times the examples and one level deeper (CI's slow run)."""
    agree(e, rows)


# ---- the z3 evaluator: the same definedness ---------------------------------------------------
def z3_defined(e: E.Expr, x: float, y: float, z: float, k: str,
               value: Any = None) -> bool:
    """verify's CzM evaluator on one concrete environment: no side condition (division,
    sqrt, pow, num, table key) can fail on the path the expression takes. With
    ``value`` (the scalar evaluator's result), also: that value is the z3 term's (up to
    1e-9 for reals; z3's abstractions of sqrt and pow only bound it)."""
    import z3

    from verifier.czm import CzmChecker, _Ctx
    from verifier.z3api import Prover

    ch = CzmChecker(MODEL, Prover())
    ch.hyps = []
    c = _Ctx(None, ["G"])
    c.agent = {"x": ch.a.num(x), "y": ch.a.num(y), "z": ch.a.num(z)}
    d = ch.typed_key("goal.d", "d", ["G"])
    ch.hyps.append(d == ch.a.num(x))
    c.goal_vars = {"k": z3.StringVal(k), "spec": z3.StringVal("G"), "d": d}
    side: list[Any] = []
    term = ch.ev(e, c, side, ch.a.boolv(True))
    hyps = [z3.BoolVal(h) if isinstance(h, bool) else h for h in ch.hyps]
    s = z3.Solver()
    s.add(*hyps)
    conds = [z3.BoolVal(f) if isinstance(f, bool) else f for _, f in side]
    s.add(z3.Not(z3.And(*conds)) if conds else z3.BoolVal(False))
    defined = bool(s.check() == z3.unsat)
    if defined and value is not None and not isinstance(value, str):
        same = z3.Solver()
        same.add(*hyps, *conds)
        if isinstance(value, bool):
            same.add(term == z3.BoolVal(value))
        elif isinstance(term, z3.ArithRef) and math.isfinite(value):
            same.add(term >= value - 1e-9, term <= value + 1e-9)
        else:
            return defined
        assert same.check() == z3.sat, f"z3 cannot give the scalar value {value!r}"
    return defined


@settings(max_examples=200, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(numbers(2), booleans(1)),
       st.tuples(st.sampled_from(SMALL), st.sampled_from(SMALL), st.sampled_from(SMALL),
                 st.sampled_from(KEYS)))
def test_scalar_and_z3_agree_on_definedness(e: E.Expr,
                                            row: tuple[float, float, float, str]) -> None:
    got = scalar(e, *row)
    assert z3_defined(e, *row, value=got[1] if got[0] == "value" else None) == \
        (got[0] == "value"), (e, row)
