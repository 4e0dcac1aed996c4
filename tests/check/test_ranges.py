"""The range warnings (goodness-range, pmf-range, div-zero): each comes with an example
the runtime's evaluator confirms, and no expression makes the checker raise."""

from __future__ import annotations

import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gmodsctl.check.checkers import check_model
from gmodsctl.check.ranges import check_ranges
from gmodsctl.model.printer import expr_text
from gmodsctl.parse import ParseFailure, parse_model
from tests.model.strategies import exprs

BASE = ("model m\ngoal G(d in {\"1\", \"5\"}, k)\ncapability c\nattribute q : quality\n"
        "attribute n : quantity\nattribute u : unbounded\ntable t = {\"a\": 0.5, \"b\": 3}\n")


def _model(goodness: str, pmf: str | None = None) -> str:
    uses = ""
    text = BASE
    if pmf is not None:
        text += f"pmf p moderates q = {pmf}\n"
        uses = " uses p"
    return text + (f"role R {{ achieves G requires c needs q, n, u{uses} "
                   f"goodness = {goodness} }}\n")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(exprs(8), st.booleans())
def test_no_expression_crashes_the_checker(e: object, as_pmf: bool) -> None:
    body = expr_text(e)  # type: ignore[arg-type]
    try:
        m = parse_model(_model("agent.c", body) if as_pmf else _model(body))
    except ParseFailure:
        return
    list(check_model(m))


def test_examples_are_real() -> None:
    """The example a warning names gives the reported value when run."""
    m = parse_model(_model("agent.c * 2 + agent.q"))
    [d] = list(check_ranges(m))
    assert d.code == "goodness-range"
    got = re.search(r"is ([-\d.e+]+), outside", d.message)
    assert got is not None and float(got.group(1)) > 1
    assert "agent.c = 1" in d.message
    m = parse_model(_model("min(1, 1 / (agent.n - 1))"))
    found = {d.code: d for d in check_ranges(m)}
    assert sorted(found) == ["div-zero", "goodness-range"]  # both, each with its example
    assert "agent.n = 1" in found["div-zero"].message
    assert "agent.n = 0" in found["goodness-range"].message
    m = parse_model(_model("agent.c", "agent.n * 0.5"))
    assert [x.code for x in check_ranges(m)] == ["pmf-range"]


def test_bounded_expressions_are_silent() -> None:
    for ok in ("min(max(agent.u, 0), 1)", "agent.c * agent.q",
               "if agent.n <= 1 then 1 else 1 / agent.n", "t[\"a\"]",
               "num(goal.d) / 5", "1 / (agent.n + 1)"):
        assert list(check_ranges(parse_model(_model(ok)))) == [], ok


def test_the_search_is_bounded_per_model(monkeypatch: object) -> None:
    """Many roles whose interval leaves [0, 1] without a concrete example cost at most
    MAX_TOTAL runtime evaluations in all (a hostile model cannot make check slow)."""
    import gmodsctl.check.ranges as R
    from gmodsctl.czm.goodness import goodness as real

    calls = 0

    def counting(*args: object, **kw: object) -> object:
        nonlocal calls
        calls += 1
        return real(*args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(R, "goodness", counting)  # type: ignore[attr-defined]
    roles = "\n".join(f"role R{i} {{ achieves G requires c needs q, u "
                      "goodness = agent.u - agent.u + agent.q }" for i in range(400))
    m = parse_model(BASE + roles + "\n")
    assert list(check_ranges(m)) == []
    assert 0 < calls <= R.MAX_TOTAL


def test_a_pmf_utilizing_an_undeclared_pmf_is_a_diagnostic_not_a_crash() -> None:
    """Found by the incremental differential test: deleting a utilized PMF's line made
    the range search evaluate it (a KeyError traceback). Now unknown-name says it."""
    text = ("model m\ngoal Root\ncapability work\nattribute a : quality lower\n"
            "pmf pb moderates a utilizes pa = pa * 2\n"
            "role R { achieves Root requires work needs a uses pb goodness = agent.a / 2 }\n")
    got = [d.code for d in check_model(parse_model(text))]
    assert "unknown-name" in got
