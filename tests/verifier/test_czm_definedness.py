"""CzM "defined" means what the runtime does (czm/scalar.py): every partial operation -
num of a string that is not a number, pow outside its domain, a number too large for a
float, a missing key read through `?` - is undefined in the verifier exactly where the
runtime raises, so `verify` never proves a goodness `run` cannot compute."""

from __future__ import annotations

import pytest

from gmodsctl.czm.goodness import goodness
from gmodsctl.czm.scalar import EvalError, GoalView
from gmodsctl.parse import parse_model
from verifier.czm import CzmChecker
from verifier.z3api import Prover, Verdict

HEAD = """model m
goal G(k{dom})
capability c
attribute x, y : quality higher
"""
ROLE = "role R {{ achieves G requires c needs x, y goodness = {g} }}\n"


def verdict(goodness_text: str, dom: str = "") -> tuple[Verdict, Verdict]:
    m = parse_model(HEAD.format(dom=dom) + ROLE.format(g=goodness_text))
    obs = {o.check: o.verdict for o in CzmChecker(m, Prover()).run()}
    return obs["defined"], obs["goodness in [0, 1]"]


def runtime(goodness_text: str, k: str, x: float = 0.5, y: float = 0.5) -> float:
    m = parse_model(HEAD.format(dom="") + ROLE.format(g=goodness_text))
    return goodness(m, m.roles[0], {"c": 1.0}, {"x": x, "y": y}, GoalView("G", {"k": k}),
                    []).value


@pytest.mark.parametrize("text, k", [
    ("min(1, max(0, num(goal.k)))", "abc"),
    ("min(1, max(0, num(goal.k)))", ""),
    ('min(1, max(0, num("1e999") * 0))', "1"),
    ("min(1, max(0, pow(agent.x - 0.5, -1)))", "1"),
    ("min(1, max(0, pow(agent.x - 1, 0.5)))", "1"),
])
def test_undefined_where_the_runtime_fails(text: str, k: str) -> None:
    assert verdict(text)[0] is Verdict.VIOLATED
    with pytest.raises(EvalError):
        runtime(text, k, x=0.5)


def test_defined_where_the_domain_spells_numbers() -> None:
    text = "min(1, max(0, num(goal.k)))"
    assert verdict(text, ' in {"1", "0.5", "2e1"}')[0] is Verdict.PROVED
    assert verdict(text, ' in {"1", "abc"}')[0] is Verdict.VIOLATED
    assert runtime(text, "0.5") == 0.5


def test_pow_is_bounded_where_it_is_defined() -> None:
    assert verdict("pow(agent.x, agent.y)") == (Verdict.PROVED, Verdict.PROVED)
    assert verdict("pow(agent.x, 2)") == (Verdict.PROVED, Verdict.PROVED)
    assert runtime("pow(agent.x, agent.y)", "1", 0.0, 0.0) == 1.0  # 0 ** 0 is 1


def test_a_default_reads_the_key_only_where_the_goal_has_it() -> None:
    m = parse_model("""model d
goal R and { goal A(k in {"1", "2"}) goal B }
capability c
role W { achieves A, B requires c goodness = min(1, max(0, num(goal.k ? "0"))) }
""")
    obs = {o.check: o.verdict for o in CzmChecker(m, Prover()).run()}
    assert obs["defined"] is Verdict.PROVED
