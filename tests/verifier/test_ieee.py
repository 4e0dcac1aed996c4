"""The definedness proof covers what runs: IEEE doubles, not the reals (issue 28). Each
case is compared with what the scalar evaluator (the runtime) computes at the
counterexample or at sampled points."""

from __future__ import annotations

import math

import pytest

from gmodsctl.czm.scalar import NonFinite
from gmodsctl.parse import parse_model
from gmodsctl.semantics.readings import CORRECTED
from verifier.ieee import CHECK, IeeeChecker
from verifier.run import Options, verify_model
from verifier.z3api import Prover, Verdict


def model(body: str) -> object:
    return parse_model("model m\ngoal G\nattribute n : quantity\nattribute q : quality\n"
                       f"role R {{ achieves G needs n, q goodness = {body} }}\n")


CASES = [
    ("1e308 * 10 - 1e308 * 10 + 0.5", Verdict.VIOLATED),        # inf - inf
    ("agent.n * 2 / (agent.n * 2 + 1)", Verdict.VIOLATED),      # inf / inf
    ("min(agent.n * 1e300 * 1e300 * 0, 1)", Verdict.VIOLATED),  # inf * 0: NaN first, kept
    ("min(1, agent.n * 1e300 * 1e300 * 0)", Verdict.PROVED),    # NaN second: min gives 1
    ("if agent.n * 1e300 > 1 then 1 else 0", Verdict.PROVED),   # inf compares fine
    ("1 / (1 + agent.n)", Verdict.PROVED),
    ("min(agent.n * 1e300 * 1e300, 1)", Verdict.PROVED),        # inf, then min: 1
    ("agent.q * 0.5", Verdict.PROVED),
]


@pytest.mark.parametrize("body,want", CASES, ids=[c[0] for c in CASES])
def test_finite_in_doubles(body: str, want: Verdict) -> None:
    (ob,) = IeeeChecker(model(body), Prover()).run()  # type: ignore[arg-type]
    assert ob.check == CHECK and ob.verdict is want, ob


def test_the_issue_case_is_not_proved_by_verify() -> None:
    rep = verify_model(model("1e308 * 10 - 1e308 * 10 + 0.5"), "<m>", CORRECTED,  # type: ignore[arg-type]
                       Options(bmc="never"))
    bad = [o for o in rep.czm if o.verdict is not Verdict.PROVED]
    assert bad and bad[0].check == CHECK and "NaN" in bad[0].detail


def test_the_runtime_refuses_a_nan_goodness_loudly() -> None:
    from gmodsctl.czm.goodness import goodness
    from gmodsctl.czm.scalar import GoalView

    m = model("agent.n * 2 / (agent.n * 2 + 1)")
    role = m.role_index["R"]  # type: ignore[attr-defined]
    with pytest.raises(NonFinite, match="nan"):
        goodness(m, role, {}, {"n": 1e308, "q": 1}, GoalView("G", {}), [])  # type: ignore[arg-type]
    assert math.isfinite(goodness(m, role, {}, {"n": 1.0, "q": 1}, GoalView("G", {}),  # type: ignore[arg-type]
                                  []).value)


def test_shipped_specs_are_finite() -> None:
    from gmodsctl.parse import parse_model_file
    from tests.conftest import ROOT
    for path in sorted((ROOT / "specs").glob("*.gmods")):
        obs = IeeeChecker(parse_model_file(path), Prover()).run()
        assert all(o.verdict is Verdict.PROVED for o in obs), (path, obs)
