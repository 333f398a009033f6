"""Probe 12's plans read as if sound: a work object tilted by keys left unread, and text holding a lone
UTF-16 surrogate (issue 14)."""

import json

import pytest

from cli_refusal import refusal
from planner.errors import PlannerError
from planner.plan import Plan
from test_plan_contract_checks import PLAN, changed


@pytest.mark.parametrize("extra", [{"pitch_deg": 30.0}, {"rx_deg": 180.0}, {"pitch_deg": 30.0, "roll_deg": 5.0}])
def test_a_work_object_key_beyond_origin_and_yaw_is_refused_naming_it(extra):
    # probe 12 plan_robot_wo_extra, plan_robot_wo_roll: RAPID was written for a level board
    with pytest.raises(PlannerError) as refused:
        Plan.from_dict(changed(lambda p: p["robot"]["workobject"].update(extra)))
    assert str(refused.value) == (
        f"plan robot workobject has the key(s) {', '.join(map(repr, extra))}, which a work object does not hold: it "
        "is origin_mm and yaw_deg alone, the board level and turned about the vertical only, so a program written "
        "with them unread would carve a level board, not the one placed as they say")


def test_a_work_object_of_its_own_keys_or_none_is_read():
    assert Plan.from_dict(PLAN).robot["workobject"]["yaw_deg"] == 90.0
    assert Plan.from_dict(changed(lambda p: p["robot"].pop("workobject"))).robot == {"variant": "irb1600-10-1.45"}


@pytest.mark.parametrize("edit, field, where, code", [
    (lambda p: p.update(planner="bool\ud800ean"), "planner", "the plan", "D800"),
    (lambda p: p["cuts"][0].update(id="p0-c\udc80001"), "id", "cut 0 of the plan", "DC80"),
    (lambda p: p["tool"].update(name="my\ud83dgouge"), "name", "plan tool", "D83D"),
    (lambda p: p.update(notes=[{"stroke": None, "action": "dropped", "reason": "x\udfff"}]), "reason",
     "note 0 of the plan", "DFFF"),
])
def test_plan_text_holding_a_lone_surrogate_is_refused_naming_the_field(tmp_path, capsys, edit, field, where, code):
    # probe 12 plan_lone_surrogate, plan_id_lone_surrogate, plan_tool_name_surrogate: read, and the cut id
    # written into the RAPID comment as another character
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(changed(edit)), encoding="ascii")   # as the probe wrote it: a \u escape
    out = tmp_path / "x.mod"
    line = refusal(["rapid", path, "--out", out], capsys)
    assert line.startswith(f"carve rapid: {field} in {where} holds a lone UTF-16 surrogate (U+{code}) at character ")
    assert "plan text must be valid Unicode" in line and not out.exists()
    paired = changed(lambda p: p["tool"].update(name="gouge \U0001F600"))   # a character past U+FFFF, both halves
    assert Plan.from_dict(json.loads(json.dumps(paired))).tool["name"] == "gouge \U0001F600"
