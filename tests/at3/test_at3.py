"""agentTool III import and export: the files of our own fixtures, the round trip, and
every kind of bad file (a diagnostic with a position, never a traceback, nothing written)."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings

from gmodsctl.at3 import At3Failure, export_model, load_at3, read_at3
from gmodsctl.at3.names import identifier
from gmodsctl.at3.writer import canonical
from gmodsctl.check.lint import lint_at3, lint_text
from gmodsctl.cli import cli
from gmodsctl.model import Model
from gmodsctl.model.printer import model_text
from gmodsctl.parse import parse_model, parse_model_file
from tests.at3.strategies import at3_models
from tests.conftest import ROOT

FILES = ROOT / "tests/at3/files"
GOAL = FILES / "WarehouseGoalModel.goal"
ROLE = FILES / "WarehouseRoleModel.role"


def roundtrip(m: Model) -> Model:
    ex = export_model(m)
    roles = [(ex.role_xml.encode(), f"{m.name}.role")] if ex.role_xml else []
    return read_at3((ex.goal_xml.encode(), f"{m.name}.goal"), roles)


def test_names_become_identifiers_deterministically() -> None:
    assert identifier("Be Super Holon") == "BeSuperHolon"
    assert identifier("Task ID") == "TaskID"
    assert identifier("BeHolon") == "BeHolon"        # identifiers are kept
    assert identifier("2nd goal") == "_2ndGoal"
    assert identifier("goal") == "goal_"             # keywords are not identifiers
    assert identifier("Überwachung") == "Uberwachung"


def test_the_warehouse_files_import_with_every_element() -> None:
    m = load_at3(GOAL)  # the sibling WarehouseRoleModel.role is found by aT3's naming
    assert m.name == "WarehouseGoalModel" and m.title == "Warehouse Goal Model"
    assert [g.name for g in m.goals] == ["RunWarehouse", "ReceiveOrders", "PickOrder",
                                         "PickByRobot", "PickByHand", "ShipOrder"]
    pick = m.goal("PickOrder")
    assert pick.decomposition == "or" and pick.parent == "RunWarehouse"
    assert dict(pick.meta)["label"] == "Pick Order" and dict(pick.meta)["number"] == "1.2"
    assert dict(pick.params[1].meta) == {"type": "Shelf", "collection": "Collection"}
    assert dict(m.goal("PickByHand").meta)["preference"] == "0.5"
    events = [(t.event, t.keys, t.source, t.target, t.positive) for t in m.triggers]
    assert events == [
        ("pickOrder", ("orderId", "shelfList"), "ReceiveOrders", "PickOrder", True),
        ("pickOrder", ("orderId", "dockId", "ordrePriority"), "ReceiveOrders", "ShipOrder", True),
        ("cancelOrder", ("orderId",), "ReceiveOrders", "PickOrder", False)]
    assert [(p.before, p.after) for p in m.precedes] == [("ReceiveOrders", "ShipOrder")]
    assert [c.name for c in m.capabilities] == ["LiftCapability", "ScanCapability"]
    picker = m.role_index["PickerRole"]
    assert picker.achieves == ("PickByRobot", "PickByHand")
    assert picker.requires == ("LiftCapability", "ScanCapability")
    assert dict(picker.meta)["score_PickByHand"] == "0.5"


def test_check_of_the_goal_file_reports_the_real_defect_at_its_xml_line() -> None:
    result = lint_at3(GOAL)
    by_code = {(d.code, d.span.line) for d in result.diagnostics}
    # the misspelt trigger key leaves ShipOrder.orderPriority without a source; the
    # warning points at the misspelt <parameter> itself (line 29), not at <triggers>
    assert ("C5.1", 25) in by_code and ("trigger-key-ignored", 29) in by_code
    c51 = [d for d in result.diagnostics if d.code == "C5.1"]
    assert len(c51) == 1 and "orderPriority" in c51[0].message
    hint = [d for d in result.diagnostics if d.code == "trigger-key-ignored"][0].message
    assert "did you mean 'orderPriority'" in hint


def test_a_goal_without_its_parents_keys_is_no_c51_error() -> None:
    """93 of the 101 C5.1 errors in the public aT3 corpus were this harmless shape."""
    text = ("model m\ngoal Root(a, b) and {\n  goal Src(a)\n  goal T(x)\n  goal U(a, y)\n}\n"
            "trigger go(x) : Src -> T\ntrigger go2(y) : Src -> U\n")
    codes = {d.code for d in lint_text(text).diagnostics}
    assert "C5.1" not in codes


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(at3_models())
def test_import_of_export_is_the_identity(m: Model) -> None:
    assert roundtrip(m) == m


@pytest.mark.parametrize("spec", sorted((ROOT / "specs").glob("*.gmods")),
                         ids=lambda p: p.stem)
def test_export_keeps_every_element_aT3_can_hold(spec: Path) -> None:
    m = parse_model_file(spec)
    back = roundtrip(m)
    c = canonical(m)
    assert [(g.name, g.keys, g.parent, g.children, g.decomposition) for g in back.goals] == \
        [(g.name, g.keys, g.parent, g.children, g.decomposition) for g in c.goals]
    assert back.triggers == c.triggers and back.precedes == c.precedes
    assert [(r.name, r.achieves, r.requires) for r in back.roles] == \
        [(r.name, tuple(g for g in r.achieves if g in m.goal_index), r.requires)
         for r in m.roles]
    # and the text form of an imported model parses back to the same model
    assert parse_model(model_text(back)) == back


BAD = {
    "not-xml": (b"<GoalDiagram><Goal id='1' name='A'>", "at3-xml", 1),
    "doctype": (b'<?xml version="1.0"?>\n<!DOCTYPE d [<!ENTITY a "aaaa">]>\n<GoalDiagram/>',
                "at3-xml", 2),
    "unknown-element": (b'<GoalDiagram>\n<Goal id="1" name="A">\n<andd/>\n</Goal>\n'
                        b"</GoalDiagram>", "at3-element", 3),
    "wrong-root": (b"<RoleDiagram/>", "at3-element", 1),
    "dangling-child": (b'<GoalDiagram>\n<Goal id="1" name="A">\n<and><child>9</child></and>'
                       b"\n</Goal>\n</GoalDiagram>", "at3-ref", 3),
    "two-roots": (b'<GoalDiagram>\n<Goal id="1" name="A"/>\n<Goal id="2" name="B"/>\n'
                  b"</GoalDiagram>", "at3-root", 3),
    "same-identifier": (b'<GoalDiagram>\n<Goal id="1" name="A"><and><child>2</child></and>'
                        b'<and><child>3</child></and></Goal>\n<Goal id="2" name="Be Holon"/>\n'
                        b'<Goal id="3" name="Be-Holon"/>\n</GoalDiagram>', None, 0),
    "two-parents": (b'<GoalDiagram>\n<Goal id="1" name="A"><and><child>2</child></and>'
                    b'<and><child>3</child></and></Goal>\n<Goal id="2" name="B"><and><child>3'
                    b'</child></and></Goal>\n<Goal id="3" name="C"/>\n</GoalDiagram>',
                    "at3-structure", 3),
    "missing-id": (b'<GoalDiagram>\n<Goal name="A"/>\n</GoalDiagram>', "at3-element", 2),
    # (issue 28) parameter keys and events are shared by name: two texts, one identifier
    "same-identifier-parameters": (
        b'<GoalDiagram>\n<Goal id="1" name="A"><parameter name="area id"/>\n'
        b'<parameter name="areaId"/></Goal>\n</GoalDiagram>', "at3-name", 3),
    "same-identifier-parameters-across-goals": (
        b'<GoalDiagram>\n<Goal id="1" name="A"><parameter name="area id"/><and><child>2'
        b'</child></and></Goal>\n<Goal id="2" name="B">\n<parameter name="area-id"/>'
        b'</Goal>\n</GoalDiagram>', "at3-name", 4),
    "same-identifier-events": (
        b'<GoalDiagram>\n<Goal id="1" name="A"><and><child>2</child><child>3</child></and>'
        b'\n<triggers name="go on"><child>3</child></triggers>\n'
        b'<triggers name="go-on"><child>3</child></triggers></Goal>\n'
        b'<Goal id="2" name="B"/>\n<Goal id="3" name="C"/>\n</GoalDiagram>', "at3-name", 4),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_goal_files_get_a_located_diagnostic_and_nothing_is_written(
        name: str, tmp_path: Path) -> None:
    data, code, line = BAD[name]
    src = tmp_path / "Bad.goal"
    src.write_bytes(data)
    out = tmp_path / "out.gmods"
    result = CliRunner().invoke(cli, ["import", str(src), "-o", str(out)])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output and "internal error" not in result.output
    assert not out.exists()
    with pytest.raises(At3Failure) as err:
        read_at3((data, str(src)))
    d = err.value.diagnostics[0]
    if code is not None:
        assert (d.code, d.span.line) == (code, line), d
    assert d.file == str(src) and d.span.line >= 1
    assert f"{src}:{d.span.line}:{d.span.col}: error[{d.code}]" in result.output


def test_same_identifier_names_both_goals() -> None:
    with pytest.raises(At3Failure) as err:
        read_at3((BAD["same-identifier"][0], "x.goal"))
    d = err.value.diagnostics[0]
    assert d.code == "at3-name" and "'Be-Holon'" in d.message and "'Be Holon'" in d.message


def test_two_capabilities_with_one_identifier_are_refused() -> None:
    """(issue 28: a seeded importer that stopped refusing this passed every test)"""
    role = ROLE.read_bytes()
    start = role.index(b"<Capability")
    end = role.index(b">", start) + 1
    el = role[start:end].decode()
    import re
    twin = re.sub(r'id="[^"]*"', 'id="twin-cap"', el)
    name = re.search(r'name="([^"]*)"', el)
    assert name is not None
    twin = twin.replace(f'name="{name.group(1)}"', f'name="{name.group(1)} "')
    twin = twin[:-1] + "/>"
    after = role.index(b"</Capability>", end) + len(b"</Capability>")
    bad = role[:after] + b"\n" + twin.encode() + role[after:]
    with pytest.raises(At3Failure) as err:
        read_at3((GOAL.read_bytes(), str(GOAL)), [(bad, "r.role")])
    d = err.value.diagnostics[0]
    assert d.code == "at3-name" and "capability" in d.message, d


def test_a_role_achieving_an_unknown_goal_is_located() -> None:
    role = ROLE.read_bytes().replace(b'name="Ship Order"', b'name="Ship Orders"')
    with pytest.raises(At3Failure) as err:
        read_at3((GOAL.read_bytes(), str(GOAL)), [(role, "r.role")])
    d = err.value.diagnostics[0]
    assert (d.code, d.file, d.span.line) == ("at3-ref", "r.role", 11)
    assert "did you mean 'Ship Order'" in d.message


def test_entity_expansion_is_refused() -> None:
    bomb = (b'<?xml version="1.0"?>\n<!DOCTYPE lolz [<!ENTITY lol "lol">'
            b'<!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">]>\n'
            b"<GoalDiagram>&lol2;</GoalDiagram>")
    with pytest.raises(At3Failure) as err:
        read_at3((bomb, "bomb.goal"))
    assert err.value.diagnostics[0].code == "at3-xml"


def test_commands_accept_goal_files() -> None:
    runner = CliRunner()
    shown = runner.invoke(cli, ["show", "--format", "gmods", str(GOAL)])
    assert shown.exit_code == 0 and "goal ShipOrder(" in shown.output
    assert "role PickerRole" in shown.output  # the sibling role model was read
    alone = runner.invoke(cli, ["show", "--format", "gmods", "--roles", str(ROLE), str(GOAL)])
    assert alone.output == shown.output
    checked = runner.invoke(cli, ["check", str(FILES)])
    assert checked.exit_code == 1 and "error[C5.1]" in checked.output
    rendered = runner.invoke(cli, ["render", "--format", "mermaid", str(GOAL)])
    assert rendered.exit_code == 0 and "PickOrder" in rendered.output


def test_import_then_export_then_import_again(tmp_path: Path) -> None:
    runner = CliRunner()
    out = tmp_path / "w.gmods"
    r = runner.invoke(cli, ["import", str(GOAL), str(ROLE), "-o", str(out)])
    assert r.exit_code == 0, r.output
    text = out.read_text(encoding="utf-8")
    assert "// WarehouseGoalModel.goal:3: <Goal name=\"Run Warehouse\">" in text
    m = parse_model(text)
    r = runner.invoke(cli, ["export", str(out), "-o", str(tmp_path / "x")])
    assert r.exit_code == 0, r.output
    again = load_at3(tmp_path / "x" / f"{m.name}.goal", [tmp_path / "x" / f"{m.name}.role"])
    assert again == m
    # the exported XML holds the original identifiers and labels
    xml = (tmp_path / "x" / f"{m.name}.goal").read_text(encoding="utf-8")
    assert 'id="a0000000-0000-4000-8000-000000000003" name="Pick Order"' in xml


def test_a_role_model_goal_nobody_achieves_may_be_unknown() -> None:
    """Role models carry copies of goals; a copy no role achieves is harmless."""
    extra = b'\t<Goal id="d9" name="Not In The Goal Model" number="9"/>\n</RoleDiagram>'
    role = ROLE.read_bytes().replace(b"</RoleDiagram>", extra)
    m = read_at3((GOAL.read_bytes(), str(GOAL)), [(role, "r.role")])
    assert [r.name for r in m.roles] == ["PickerRole", "ShipperRole"]


ACTOR = ('\t<Actor id="a0000000-0000-4000-8000-000000000001" name="Floor Manager" x="5" '
         'y="6" width="-1" height="-1">\n\t\t<associates name="uses">\n\t\t\t<child>'
         'r0000000</child>\n\t\t</associates>\n\t</Actor>\n')


def test_role_diagrams_with_actors_import_and_export_them(tmp_path: Path) -> None:
    """An unmodified aT3 role diagram may hold use-case ``<Actor>``s (issue 25): they
    have no meaning for gmodsctl, are kept as annotations and written back."""
    goal = FILES / "WarehouseGoalModel.goal"
    role = (FILES / "WarehouseRoleModel.role").read_text(encoding="utf-8")
    with_actor = role.replace("</RoleDiagram>", ACTOR + "</RoleDiagram>")
    m = read_at3((goal.read_bytes(), str(goal)), [(with_actor.encode(), "x.role")])
    kept = [v for k, v in m.meta if k.startswith("actor_")]
    assert kept == ['<Actor id="a0000000-0000-4000-8000-000000000001" name="Floor Manager" '
                    'x="5" y="6" width="-1" height="-1"><associates name="uses"><child>'
                    'r0000000</child></associates></Actor>']
    ex = export_model(m)
    assert ex.role_xml is not None and kept[0] in ex.role_xml
    again = read_at3((ex.goal_xml.encode(), "g.goal"), [(ex.role_xml.encode(), "r.role")])
    assert [v for k, v in again.meta if k.startswith("actor_")] == kept
    assert [r.name for r in again.roles] == [r.name for r in m.roles]


def test_import_pairs_the_sibling_role_model(tmp_path: Path) -> None:
    runner = CliRunner()
    goal = str(FILES / "WarehouseGoalModel.goal")
    r = runner.invoke(cli, ["import", goal])
    assert r.exit_code == 0 and "paired" in r.stderr and "\nrole " in r.stdout
    r = runner.invoke(cli, ["import", "--no-roles", goal])
    assert r.exit_code == 0 and "\nrole " not in r.stdout and "paired" not in r.stderr
    r = runner.invoke(cli, ["import", "--no-roles", goal,
                            str(FILES / "WarehouseRoleModel.role")])
    assert r.exit_code == 2


def test_diagnostics_on_goal_files_speak_the_files_terms_with_the_caret_under_the_tag(
        ) -> None:
    """Names as the file spells them, and a caret under the element on a tab-indented
    line (issue 25)."""
    r = CliRunner().invoke(cli, ["check", str(FILES / "WarehouseGoalModel.goal")])
    out = r.output
    assert "leaf goal 'Receive Orders'" in out and "'ReceiveOrders'" not in out
    lines = out.splitlines()
    for i, line in enumerate(lines):
        if line.startswith(" 16 | "):
            src, marks = line[len(" 16 | "):], lines[i + 1][len(" 16 | "):]
            assert src.index("<Goal") == marks.index("^")
            break
    else:
        raise AssertionError(out)


def test_did_you_mean_prefers_a_key_of_the_same_at3_type() -> None:
    """'arae' is as close to 'area' as to 'aria': the key's aT3 type decides."""
    src = """model typedkeys
goal Root and {
    goal Src
    goal Dst(@type("String") area, @type("Int") aria)
}
@type_arae("TYPE") trigger t(arae, area, aria) : Src -> Dst
"""
    for cls, want in (("Int", "aria"), ("String", "area")):
        diags = [d for d in lint_text(src.replace("TYPE", cls), "x.gmods").diagnostics
                 if d.code == "trigger-key-ignored"]
        assert len(diags) == 1 and f"did you mean '{want}'" in diags[0].message, cls
