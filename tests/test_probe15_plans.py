"""Probe 15 at plans, their options and their programs (issue 14): a plan in radians, options a planner cannot
use, a scallop in metres, an --out that is no RAPID module name, a Plan given to the workshop, a Board line in
metres and a key that is not text, each refused in one line naming what and where."""

import dataclasses

import pytest

from planner.errors import PlannerError
from planner.plan import Cut, Plan

FRAMES = tuple({"x_mm": x, "y_mm": 100.0, "heading_deg": 0.0, "s_mm": x - 50.0, "grain_angle_deg": 0.0,
                "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": 15.0, "target_length_mm": 20.0}
               for x in (50.0, 60.0, 70.0))
PLAN = Plan(board={"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0, "grain_direction_deg": 0.0,
                   "species": "lime"}, tool={"name": "gouge-9-20", "width_mm": 20.0, "radius_mm": 10.0},
            cuts=(Cut("c1", 0, FRAMES),))


def _with_angles(angles) -> dict:
    data = PLAN.to_dict()
    for frame, angle in zip(data["cuts"][0]["frames"], angles):
        frame["tool_angle_deg"] = angle
    return data


def test_a_plan_whose_every_tool_angle_reads_as_radians_is_refused():
    with pytest.raises(PlannerError, match=r"^every tool_angle_deg of the plan is at most 0\.5236 \(3 frames\); .*"
                                           r"1\.571 is 90 deg in radians: are they radians\? give degrees$"):
        Plan.from_dict(_with_angles([0.5236] * 3))


@pytest.mark.parametrize("angles", [[30.0] * 3, [1.5, 2.0, 2.5], [90.0] * 3])
def test_a_plan_with_one_tool_angle_past_pi_over_2_is_read(angles):
    # One angle over pi/2 is degrees (no radian is): the rule is the dataset's, for the whole plan.
    assert [f["tool_angle_deg"] for f in Plan.from_dict(_with_angles(angles)).cuts[0].frames] == angles


@pytest.mark.parametrize("section, path", [("board", "plan board"), ("tool", "plan tool")])
def test_a_key_that_is_not_text_is_refused_in_a_section(section, path):
    data = PLAN.to_dict()
    data[section][5] = 1
    with pytest.raises(PlannerError, match=rf"^{path} has the key 5, an int; every key in a plan must be text"):
        Plan.from_dict(data)


def test_a_key_that_is_not_text_is_refused_in_a_frame_and_at_the_top():
    data = PLAN.to_dict()
    data["cuts"][0]["frames"][1][(1,)] = 2
    with pytest.raises(PlannerError, match=r"^plan cuts\[0\]\.frames\[1\] has the key \(1,\), a tuple; "):
        Plan.from_dict(data)
    with pytest.raises(PlannerError, match=r"^the plan's top level has the key 7, an int; "):
        Plan.from_dict({**PLAN.to_dict(), 7: "x"})


def test_save_refuses_a_plan_built_with_a_key_that_is_not_text(tmp_path):
    plan = dataclasses.replace(PLAN, board={**PLAN.board, 5: 1})
    with pytest.raises(PlannerError, match=r"is not written: plan board has the key 5, an int"):
        plan.save(tmp_path / "p.json")
    assert not (tmp_path / "p.json").exists()
