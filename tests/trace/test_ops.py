"""Trace operations are one closed set (issue 11): the union mypy checks matches against
and the runtime tuple are the same classes, and a non-operation is refused in words."""

from __future__ import annotations

import typing

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gmodsctl.parse import parse_model
from gmodsctl.runtime.engine import Engine, Refused
from gmodsctl.trace import ops as T
from gmodsctl.trace.run import apply


def test_union_and_tuple_agree() -> None:
    assert set(typing.get_args(T.Operation)) == set(T.OPERATIONS)
    assert all(issubclass(c, T.Op) for c in T.OPERATIONS)


def test_apply_refuses_what_is_not_an_operation() -> None:
    e = Engine(parse_model("model m\ngoal A\n"))
    with pytest.raises(Refused, match="is not an operation"):
        apply(e, T.Expect("constraints", text="expect constraints hold"))
    assert apply(e, T.Start(())).created == ["A[1]"]


def test_every_operation_is_one_complete_definition() -> None:
    """Each grammar `operation` alternative is built by exactly one Step class, and each
    Step class implements build, render and apply (no abstract method left)."""
    import inspect
    import re

    from tests.conftest import ROOT

    grammar = (ROOT / "grammar/trace.lark").read_text()
    block = re.search(r"\?operation:(.*?)\n(?!\s*\|)", grammar, re.S)
    assert block is not None
    alternatives = set(re.findall(r"[a-z_]+", block.group(1)))
    rules = set(re.findall(r"(?m)->\s*([a-z_]+)$", grammar)) | \
        set(re.findall(r"(?m)^([a-z_]+):", grammar))
    built = set(T.BY_RULE)
    # reorganize is one grammar rule with two aliases
    assert alternatives - {"reorganize"} <= built and built - alternatives == \
        {"reorganize_with", "reorganize_off"}
    assert built <= rules
    assert set(T.OPERATIONS) == set(T.BY_RULE.values())
    for cls in T.OPERATIONS:
        assert not inspect.isabstract(cls), cls
        assert cls.KIND and cls.RULES


NAME = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True).filter(
    lambda s: s not in {"to", "as", "by", "from", "under", "with", "seed", "off", "agent",
                        "possesses", "has", "hold", "is", "of", "not", "count", "expect",
                        "refused", "model", "semantics", "start", "assign", "unassign",
                        "event", "achieve", "fail", "modify", "create", "remove", "add",
                        "set", "allocate", "reorganize", "constraints", "property",
                        "notified", "assigned", "unassigned"})
INST = st.builds(lambda n, i: f"{n.capitalize()}[{i}]", NAME, st.integers(1, 99))
VALUE = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=8)
KVS = st.lists(st.tuples(NAME, VALUE), max_size=3, unique_by=lambda kv: kv[0]).map(tuple)
NUM = st.sampled_from([0.0, 1.0, 0.25, 3.5, 100.0])
NKVS = st.lists(st.tuples(NAME, NUM), max_size=2, unique_by=lambda kv: kv[0]).map(tuple)
STEPS = st.one_of(
    st.builds(T.Start, KVS),
    st.builds(T.Assign, NAME, INST, st.none() | NAME),
    st.builds(T.Unassign, NAME, INST),
    st.builds(T.Event, NAME, KVS, INST),
    st.builds(T.Achieve, INST), st.builds(T.Fail, INST), st.builds(T.Remove, INST),
    st.builds(T.Modify, INST, KVS.filter(bool)),
    st.builds(T.Create, NAME, KVS, INST),
    st.builds(T.AddAgent, NAME, st.none() | NAME, NKVS, NKVS),
    st.builds(T.RemoveAgent, NAME),
    st.builds(T.SetValue, NAME, st.sampled_from(["possesses", "has"]), NAME, NUM),
    st.builds(T.Allocate, st.sampled_from(["greedy", "exact", "round-robin"]),
              st.none() | st.integers(0, 99)),
    st.builds(T.Reorganize, st.none() | st.sampled_from(["greedy", "exact"])),
)


@given(st.lists(STEPS, min_size=1, max_size=6))
@settings(max_examples=200, deadline=None)
def test_every_operation_prints_and_parses_back(steps: list[T.Step]) -> None:
    from gmodsctl.trace.parse import parse_trace
    from gmodsctl.trace.printer import op_text

    text = "\n".join(op_text(s) for s in steps) + "\n"
    assert list(parse_trace(text).ops) == steps, text
