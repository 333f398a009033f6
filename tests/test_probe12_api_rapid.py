"""The twelfth probe's Python API findings in timing and RAPID (issue 14): a plan's dict where a Plan is
wanted, a robot of the wrong type, a module that check-rapid would refuse and a speed limit that is no
limit, each refused where given in one line naming it, not failed deep inside (AttributeError, TypeError)
or taken (a .txt module written, a limit of -1 flagging every speed)."""

import json

import numpy as np
import pytest

from planner.cli import ranges
from planner.errors import PlannerError
from planner.motion import time_plan
from planner.plan import Cut, Plan
from planner.rapid.checker import check_rapid
from planner.rapid.writer import write_rapid
from targets.board import Board

FRAMES = tuple({"x_mm": x, "y_mm": 100.0, "heading_deg": 0.0, "s_mm": x - 50.0, "grain_angle_deg": 0.0,
                "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": 15.0, "target_length_mm": 20.0}
               for x in (50.0, 60.0, 70.0))
PLAN = Plan(board={"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0, "grain_direction_deg": 0.0,
                   "species": "lime"}, tool={"name": "gouge-9-20", "width_mm": 20.0, "radius_mm": 10.0},
            cuts=(Cut("c1", 0, FRAMES),))
AS_DICT = ("plan is a dict; it must be a planner.plan.Plan: Plan.from_dict(d) makes one from a plan's dict (checking "
           "it as contract 2), Plan.load(path) from its JSON file")


@pytest.fixture(scope="module")
def module(tmp_path_factory):
    path = tmp_path_factory.mktemp("rapid") / "demo.mod"
    write_rapid(PLAN, path)
    return path


@pytest.mark.parametrize("call", [lambda tmp: time_plan(PLAN.to_dict()),
                                  lambda tmp: write_rapid(json.loads(json.dumps(PLAN.to_dict())), tmp / "a.mod")])
def test_a_plans_dict_is_refused_naming_how_to_make_a_plan(tmp_path, call):
    """T: time_plan(dict) and write_rapid(dict) raised "'dict' object has no attribute 'cuts'"."""
    with pytest.raises(PlannerError) as error:
        call(tmp_path)
    assert str(error.value) == AS_DICT
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("call, message", [
    (lambda tmp: write_rapid(PLAN, tmp / "a.mod", robot=Board()),
     "robot is Board(length_mm=300.0, width_mm=200.0..., a Board; it must be a robot_model.Robot or a variant's name "
     "(str), e.g. 'irb1600-10-1.45'"),
    (lambda tmp: time_plan(PLAN, robot=3), "robot is 3, an int; it must be a robot_model.Robot or a variant's name "
                                           "(str), e.g. 'irb1600-10-1.45'"),
    (lambda tmp: time_plan(PLAN, tool="gouge"), "tool is 'gouge', a str; it must be a robot_model.GougeTool or None"),
    (lambda tmp: write_rapid(PLAN, tmp / "a.txt"), f"RAPID module path {{tmp}}/a.txt names a .txt file; a module is "
                                                   "written as FILE.mod, the name check-rapid reads (and its parts "
                                                   "FILE_2.mod, ...)"),
    (lambda tmp: write_rapid(PLAN, tmp / "a"), "RAPID module path {tmp}/a names a file without a suffix; a module is "
                                               "written as FILE.mod, the name check-rapid reads (and its parts "
                                               "FILE_2.mod, ...)"),
])
def test_timing_and_writing_refuse_what_they_cannot_use(tmp_path, call, message):
    """T: write_rapid(robot=Board()) raised "'Board' object has no attribute 'name'"; S: write_rapid wrote a
    .txt module that check_rapid then refused."""
    with pytest.raises(PlannerError) as error:
        call(tmp_path)
    assert str(error.value) == message.format(tmp=tmp_path)
    assert not list(tmp_path.iterdir())


def test_a_module_suffix_in_capitals_is_still_written_and_checked(tmp_path):
    assert write_rapid(PLAN, tmp_path / "Demo.MOD").name == "Demo"
    assert check_rapid(tmp_path / "Demo.MOD").is_success()


FASTEST = "it must be a number of mm/s in (0, 7000], up to RAPID's fastest speeddata v7000"


@pytest.mark.parametrize("options, message", [
    (dict(max_speed_mm_s="250"), f"max_speed_mm_s is '250', a str; {FASTEST}"),
    (dict(max_speed_mm_s=-1), f"max_speed_mm_s is -1; {FASTEST}"),
    (dict(max_speed_mm_s=float("inf")), f"max_speed_mm_s is inf; {FASTEST}"),
    (dict(margin_deg="2"), "margin_deg is '2', a str; it must be a number of degrees >= 0 and below 105, half of "
                           "joint_2's range"),
    (dict(margin_deg=-400), "margin_deg is -400; it must be a number of degrees >= 0 and below 105, half of joint_2's "
                            "range"),
    (dict(board_thickness_mm="40"), "board_thickness_mm is '40', a str; it must be a number of mm in (2, 1000], a "
                                    "board's thickness, or None"),
    (dict(plan=PLAN.to_dict()), AS_DICT),
    (dict(robot=3), "robot is 3, an int; it must be a robot_model.Robot or a variant's name (str), e.g. "
                    "'irb1600-10-1.45'"),
])
def test_check_rapid_refuses_limits_it_cannot_hold_a_program_to(module, options, message):
    """T: max_speed_mm_s '250' raised "'<=' not supported"; S: a limit of -1 flagged every speed of a good
    program instead of being refused, as carve check-rapid --max-speed-mm-s is."""
    with pytest.raises(PlannerError) as error:
        check_rapid(module, **options)
    assert str(error.value) == message


def test_check_rapids_speed_range_is_the_command_lines_and_good_limits_pass(module):
    assert (ranges.TOOL_SPEED_MM_S.low, ranges.TOOL_SPEED_MM_S.high, ranges.TOOL_SPEED_MM_S.above) == (0.0, 7000.0, True)
    assert check_rapid(module, max_speed_mm_s=np.float64(7000.0), margin_deg=0, plan=PLAN,
                       board_thickness_mm=40).is_success()
    assert check_rapid(module).is_success() and time_plan(PLAN).is_success()
