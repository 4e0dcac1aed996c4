"""The interval evaluator is sound: for agent values in their declared ranges, every
number the scalar evaluator gives lies in the interval (hypothesis)."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.czm.interval import Interval, IntervalEnv, bound
from gmodsctl.czm.scalar import Env, EvalError, GoalView, evaluate
from gmodsctl.model import expr as E
from gmodsctl.parse import parse_model

MODEL = parse_model("model m\ngoal G(d in {\"1\", \"4\"})\ncapability c\n"
                    "attribute q : quality\nattribute n : quantity\nattribute u : unbounded\n"
                    "table t = {\"a\": 0.5, \"b\": 3}\n")
RANGES = {"c": Interval(0, 1), "q": Interval(0, 1), "n": Interval(0, math.inf),
          "u": Interval(-math.inf, math.inf)}

leaves = st.one_of(
    st.floats(-5, 5, allow_nan=False).map(E.Num),
    st.sampled_from(["c", "q", "n", "u"]).map(lambda x: E.Ref(("agent", x))),
    st.just(E.Call("num", (E.Ref(("goal", "d")),))),
    st.sampled_from(["a", "b"]).map(lambda k: E.Index("t", E.Str(k))),
)


def _extend(inner: st.SearchStrategy[E.Expr]) -> st.SearchStrategy[E.Expr]:
    cmp = st.tuples(st.sampled_from(["<", "<=", ">", ">=", "=="]), inner, inner).map(
        lambda t: E.Binary(*t))
    return st.one_of(
        st.tuples(st.sampled_from(["+", "-", "*", "/"]), inner, inner).map(
            lambda t: E.Binary(*t)),
        inner.map(E.Neg),
        st.tuples(st.sampled_from(["min", "max"]), inner, inner).map(
            lambda t: E.Call(t[0], (t[1], t[2]))),
        inner.map(lambda x: E.Call("abs", (x,))),
        inner.map(lambda x: E.Call("sqrt", (x,))),
        st.tuples(cmp, inner, inner).map(lambda t: E.If(*t)),
        st.tuples(inner, inner).map(lambda t: E.Let((("v", t[0]),), E.Binary("*", E.Ref(("v",)),
                                                                         t[1]))),
    )


exprs = st.recursive(leaves, _extend, max_leaves=10)
values = st.fixed_dictionaries({
    "c": st.floats(0, 1), "q": st.floats(0, 1), "n": st.floats(0, 1e3),
    "u": st.floats(-1e3, 1e3)})


@settings(max_examples=400, deadline=None)
@given(exprs, values, st.sampled_from(["1", "4"]))
def test_every_value_is_in_the_interval(e: E.Expr, agent: dict[str, float], d: str) -> None:
    env = IntervalEnv(RANGES, keys={"d": Interval(1, 4)}, tables={"t": Interval(0.5, 3)})
    box = bound(e, env)
    try:
        v = evaluate(e, Env(MODEL, agent, GoalView("G", {"d": d}), {}, []))
    except (EvalError, OverflowError, ZeroDivisionError):
        return
    if isinstance(v, bool) or not isinstance(v, float | int) or math.isnan(v):
        return
    if math.isinf(v):
        # (issue 28: the slack of an infinite value is inf and its bound NaN)
        assert (box.lo == -math.inf) if v < 0 else (box.hi == math.inf), (box, v)
        return
    slack = 1e-9 * max(1.0, abs(v))
    assert box.lo - slack <= v <= box.hi + slack, (box, v)


def test_division_by_a_range_holding_zero_is_recorded() -> None:
    env = IntervalEnv(RANGES)
    got = bound(E.Binary("/", E.Num(1), E.Ref(("agent", "n"))), env)
    assert got == Interval(-math.inf, math.inf) and len(env.divisors) == 1
    env = IntervalEnv(RANGES)
    got = bound(E.Binary("/", E.Num(1), E.Binary("+", E.Ref(("agent", "n")), E.Num(1))), env)
    assert got == Interval(0, 1) and env.divisors == []


def test_an_infinite_value_is_in_an_unbounded_interval() -> None:
    """The case that failed at random (issue 28): 1 / a subnormal overflows to inf."""
    e = E.Neg(E.Call("sqrt", (E.Binary("/", E.Num(1), E.Num(2.2250738585e-313)),)))
    test_every_value_is_in_the_interval.hypothesis.inner_test(  # type: ignore[attr-defined]
        e, {"c": 0.0, "q": 0.0, "n": 0.0, "u": 0.0}, "1")
