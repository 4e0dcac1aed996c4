"""Trace operations are one closed set (issue 11): the union mypy checks matches against
and the runtime tuple are the same classes, and a non-operation is refused in words."""

from __future__ import annotations

import typing

import pytest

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
