"""Typed parameters (issue 26): declarations, values checked by type wherever they enter
(start, events, modifications, values copied down by Function 5.11 and Eq. 5.7), typed
reads in goodness, PMFs and properties, and the evaluators' agreement on them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from gmodsctl.cli import cli
from gmodsctl.czm.goodness import goodness
from gmodsctl.czm.scalar import GoalView
from gmodsctl.czm.vector import goodness_vec
from gmodsctl.model import Model
from gmodsctl.model.printer import model_text
from gmodsctl.model.types import problem, read
from gmodsctl.parse import parse_model
from gmodsctl.parse.errors import ParseFailure
from gmodsctl.runtime.engine import Engine, Refused
from tests.conftest import ROOT

MODEL = """model typed
goal Root(area, distance) and {
    goal Go(area, distance : number in [0, 100], count : int in [1, 10], flag : bool,
            level in {"LOW", "HIGH"})
    goal Leg(distance : number in [0, 50])
}
trigger go(count, flag, level) : Root -> Go
trigger leg : Root -> Leg
capability drive
role Driver { achieves Go  requires drive
    goodness = if goal.flag then min(goal.distance / 100 + goal.count / 100, 1) else 0 }
role Walker { achieves Leg  requires drive  goodness = goal.distance / 50 }
"""


def model() -> Model:
    return parse_model(MODEL)


def test_declarations_parse_and_print_back() -> None:
    m = model()
    go = m.goal("Go")
    assert [(p.name, p.type, p.range, p.domain) for p in go.params] == [
        ("area", "string", None, None), ("distance", "number", (0.0, 100.0), None),
        ("count", "int", (1.0, 10.0), None), ("flag", "bool", None, None),
        ("level", "string", None, ("LOW", "HIGH"))]
    assert parse_model(model_text(m)) == m


@pytest.mark.parametrize("decl, message", [
    ("k : float", "unknown parameter type 'float'"),
    ("k in [0, 1]", "a range [lo, hi] needs `: number`"),
    ("k : number in {\"a\"}", "a finite domain {...} is for strings"),
    ("k : number in [5, 1]", "is empty (lo > hi)"),
    ("k : int in [0.5, 3]", "its range needs whole numbers"),
    ("k : bool in [0, 1]", "a range [lo, hi] needs"),
])
def test_bad_declarations_are_located(decl: str, message: str) -> None:
    with pytest.raises(ParseFailure) as err:
        parse_model(f"model m\ngoal Root({decl})\n")
    assert message in err.value.message
    assert err.value.span.line == 2 and err.value.span.col >= 11


@pytest.mark.parametrize("ptype, text, ok", [
    ("number", "2.209", True), ("number", "-0.5", False), ("number", "1e2", True),
    ("number", "far", False), ("number", "nan", False), ("number", "inf", False),
    ("number", "100.0001", False), ("int", "3", True), ("int", "3.0", False),
    ("bool", "true", True), ("bool", "True", False), ("bool", "1", False)])
def test_values_by_type(ptype: str, text: str, ok: bool) -> None:
    rng = " in [0, 100]" if ptype != "bool" else ""
    p = parse_model(f"model m\ngoal Root(k : {ptype}{rng})\n").goal("Root").params[0]
    assert (problem(p, text) is None) == ok


def started() -> Engine:
    e = Engine(model())
    e.start({"area": "north", "distance": "12.5"})
    return e


def test_event_values_are_checked_with_what_the_parent_copies() -> None:
    e = started()
    e.event("go", {"count": "3", "flag": "true", "level": "LOW"}, "Root[1]")
    assert e.get("Go[1]").values["distance"] == "12.5"
    e.modify("Root[1]", {"distance": "80"})          # Leg is not there yet: accepted
    with pytest.raises(Refused, match=r"Leg.distance: expected a number in \[0, 50\]"):
        e.event("leg", {}, "Root[1]")                # an untyped 80 into a typed [0, 50]
    assert "Leg[1]" not in e.instances
    with pytest.raises(Refused, match="expected an integer in"):
        e.event("go", {"count": "11", "flag": "true", "level": "LOW"}, "Root[1]")
    with pytest.raises(Refused, match="expected true or false"):
        e.event("go", {"count": "1", "flag": "yes", "level": "LOW"}, "Root[1]")


def test_a_modification_copied_into_a_typed_key_is_checked_and_undone() -> None:
    e = started()
    e.event("go", {"count": "3", "flag": "true", "level": "LOW"}, "Root[1]")
    e.modify("Root[1]", {"distance": "40"})
    e.event("leg", {}, "Root[1]")
    before = {i: (dict(x.values), dict(x.mod), dict(x.init)) for i, x in e.instances.items()}
    with pytest.raises(Refused, match=r"copied to Leg\[1\] by Eq. 5.7"):
        e.modify("Root[1]", {"distance": "70"})      # Go accepts 70, Leg does not
    after = {i: (dict(x.values), dict(x.mod), dict(x.init)) for i, x in e.instances.items()}
    assert after == before
    e.modify("Root[1]", {"distance": "45.5"})
    assert e.get("Leg[1]").values["distance"] == "45.5"
    assert e.get("Go[1]").values["distance"] == "45.5"


def test_goodness_reads_typed_keys_directly() -> None:
    m = model()
    r = m.role_index["Driver"]
    g = GoalView("Go", {"area": "a", "distance": "30", "count": "5", "flag": "true",
                        "level": "LOW"})
    assert goodness(m, r, {"drive": 1.0}, {}, g, []).value == pytest.approx(0.35)
    off = GoalView("Go", {**g.values, "flag": "false"})
    assert goodness(m, r, {"drive": 1.0}, {}, off, []).value == 0.0


@given(d=st.floats(0, 100, allow_nan=False), c=st.integers(1, 10), flag=st.booleans())
def test_scalar_and_vector_evaluators_agree_on_typed_keys(d: float, c: int, flag: bool
                                                           ) -> None:
    import numpy as np

    m = model()
    r = m.role_index["Driver"]
    values = {"area": "a", "distance": repr(d), "count": str(c),
              "flag": "true" if flag else "false", "level": "HIGH"}
    scalar = goodness(m, r, {"drive": 1.0}, {}, GoalView("Go", values), []).value
    vec = goodness_vec(m, r, {"drive": 1.0}, values, "Go", 3, {}, np.zeros(3))
    assert vec.tolist() == [scalar] * 3
    p = m.goal("Go").param("distance")
    assert p is not None and read(p, repr(d)) == d


def test_verify_proves_the_range_from_the_declared_bounds(tmp_path: Path) -> None:
    f = tmp_path / "typed.gmods"
    f.write_text(MODEL, encoding="utf-8")
    r = CliRunner().invoke(cli, ["verify", str(f), "--format", "json"])
    assert r.exit_code == 0, r.output
    # a bound one unit too wide is refuted with a value inside the declared range
    f.write_text(MODEL.replace("number in [0, 50]", "number in [0, 51]"), encoding="utf-8")
    r = CliRunner().invoke(cli, ["verify", str(f)])
    assert r.exit_code == 1 and "goal.distance = " in r.output


def test_retrieval_takes_real_distances_and_check_reads_the_types() -> None:
    r = CliRunner().invoke(cli, ["run", str(ROOT / "examples/retrieval/real-distances.trace"),
                                 "--log", "jsonl"])
    assert r.exit_code == 0, r.output
    summary = json.loads(r.output.strip().splitlines()[-1])
    assert summary["failed"] == 0 if "failed" in summary else True
    r = CliRunner().invoke(cli, ["check", str(ROOT / "specs/retrieval.gmods")])
    assert r.exit_code == 0 and "0 warnings" in r.output


def test_properties_compare_typed_keys_as_numbers(tmp_path: Path) -> None:
    f = tmp_path / "p.gmods"
    f.write_text(MODEL + "property Short : always forall g in Go: g.distance <= 20\n",
                 encoding="utf-8")
    r = CliRunner().invoke(cli, ["verify", str(f), "--property", "Short"])
    assert r.exit_code == 1, r.output          # modify Root distance="100" reaches Go
    assert "violated" in r.output
    f.write_text(MODEL + "property Bad : always forall g in Go: g.level <= 20\n",
                 encoding="utf-8")
    r = CliRunner().invoke(cli, ["check", str(f)])
    assert r.exit_code == 1 and "property-type" in r.output


@pytest.mark.parametrize("parent, child, ok", [
    ("k", "k : number in [0, 1]", True),                       # untyped: checked at run time
    ("k : bool", "k : number", False),
    ("k : int in [1, 2]", "k : number in [1.5, 1.7]", False),
    ("k : number in [0.5, 0.9]", "k : int", False),
    ("k : number in [0, 10]", "k : int in [5, 20]", True),
    ('k in {"x", "2"}', "k : int", True),
    ('k in {"x"}', "k : number", False),
    ("k : number", 'k in {"LOW"}', False),
])
def test_key_type_warns_exactly_when_no_value_fits_both(parent: str, child: str, ok: bool
                                                        ) -> None:
    from gmodsctl.check.lint import lint_text

    src = f"model m\ngoal Root({parent}) and {{\n    goal A({child})\n}}\n"
    codes = [d.code for d in lint_text(src, "m.gmods").diagnostics]
    assert ("key-type" not in codes) == ok, codes
