"""The twelfth probe's Python API findings in reading and planning (issue 14): a dataset path that is no
path, a numpy integer pass, a switch given as a str and a grid, depth or board given beside a heightfield
that has its own, each refused (or taken) where given in one line, not failed in pathlib, refused as not
an integer, read as true ('false' is truthy) or ignored without a word."""

import json

import numpy as np
import pytest
from PIL import Image

from nets.dataset import load_dataset
from nets.errors import DatasetError
from planner.api import plan_target
from planner.errors import PlannerError
from planner.plan import Cut, Plan
from targets.board import Board
from targets.errors import TargetError
from targets.io import load_target
from targets.patterns import pattern

FRAMES = tuple({"x_mm": x, "y_mm": 100.0, "heading_deg": 0.0, "s_mm": x - 50.0, "grain_angle_deg": 0.0,
                "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": 15.0, "target_length_mm": 20.0}
               for x in (50.0, 60.0, 70.0))
PLAN = Plan(board={"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0, "grain_direction_deg": 0.0,
                   "species": "lime"}, tool={"name": "gouge-9-20", "width_mm": 20.0, "radius_mm": 10.0},
            cuts=(Cut("c1", 0, FRAMES), Cut("c2", 0, FRAMES)))


@pytest.mark.parametrize("path, shown", [(5, "int 5"), (None, "NoneType None"), (b"runs.csv", "bytes b'runs.csv'")])
def test_a_dataset_path_that_is_no_path_is_named_as_plan_load_names_it(path, shown):
    """T: load_dataset(5) and load_dataset(None) raised pathlib's TypeError."""
    with pytest.raises(DatasetError) as error:
        load_dataset(path)
    assert str(error.value) == f"cut dataset path is {shown}; it must be a file path (str or pathlib.Path)"


def test_a_numpy_integer_pass_is_an_integer():
    """M: Plan.from_dict with np.int64(0) as a pass was refused as 'must be an integer'."""
    data = json.loads(json.dumps(PLAN.to_dict()))
    for cut, index in zip(data["cuts"], (np.int64(0), np.uint8(1))):
        cut["pass"] = index
    plan = Plan.from_dict(data)
    assert [type(cut.pass_index) for cut in plan.cuts] == [int, int]
    assert json.loads(json.dumps(plan.to_dict()))["cuts"][1]["pass"] == 1
    for wrong in (np.bool_(True), True, 1.0, np.int64(5000)):
        data["cuts"][0]["pass"] = wrong
        with pytest.raises(PlannerError, match=r"^pass of cut 'c1' is .*; it must be an integer in \[0, 1000\]"):
            Plan.from_dict(data)


@pytest.fixture(scope="module")
def png(tmp_path_factory):
    path = tmp_path_factory.mktemp("png") / "g.png"
    Image.fromarray(np.array([[255, 0, 51], [102, 204, 255]], dtype=np.uint8)).save(path)
    return path


@pytest.mark.parametrize("invert, shown", [("false", "'false', a str"), (1, "1, an int"), (None, "None, a NoneType")])
def test_invert_takes_a_bool_only(png, invert, shown):
    """S: load_target(png, invert='false') inverted the image ('false' is truthy)."""
    with pytest.raises(TargetError) as error:
        load_target(png, pixel_mm=0.5, depth_mm=6.0, invert=invert)
    assert str(error.value) == f"invert is {shown}; it must be True or False (a bool)"
    straight = load_target(png, pixel_mm=0.5, depth_mm=6.0, invert=np.False_).depth_mm
    np.testing.assert_allclose(load_target(png, pixel_mm=0.5, depth_mm=6.0, invert=True).depth_mm, 6.0 - straight)


@pytest.mark.parametrize("option", ["guard", "progress"])
@pytest.mark.parametrize("value, shown", [("no", "'no', a str"), ("false", "'false', a str"), (0, "0, an int")])
def test_plan_targets_switches_take_a_bool_only(option, value, shown):
    """S: plan_target(guard='no') planned with the guard on, progress='false' printed progress bars."""
    with pytest.raises(PlannerError) as error:
        plan_target("pattern:waves", planner="boolean", pixel_mm=4, **{option: value})
    assert str(error.value) == f"{option} is {shown}; it must be True or False (a bool)"


WAVES = pattern("waves", pixel_mm=4.0)


@pytest.mark.parametrize("options, message", [
    (dict(pixel_mm=1), "pixel_mm is given as 1 mm, but the target, a Heightfield, has its own 4 mm grid, so which is "
                       "meant is ambiguous: leave pixel_mm out, or give a target on the grid meant (load_target(source, "
                       "pixel_mm=...))"),
    (dict(board=Board(100, 100, 40)),
     "board is given as 100 x 100 x 40 mm of lime, grain 0 deg, but the target, a Heightfield, is on its own board, "
     "300 x 200 x 40 mm of lime, grain 0 deg, so which is meant is ambiguous: leave board out, or give a target on "
     "the board meant (load_target(source, board=...))"),
    (dict(depth_mm=3.0), "depth_mm is given as 3.0, but the target, a Heightfield, carries its own depths (up to "
                         "3.97148 mm): leave depth_mm out, or scale its depth_mm array"),
    (dict(pixel_mm="4"), "pixel_mm is '4', a str; it must be a finite number > 0 mm or None"),
    (dict(board="lime"), "board is 'lime', a str; it must be a targets.board.Board or None"),
])
def test_a_grid_depth_or_board_beside_a_heightfield_is_refused_where_it_differs(options, message):
    """S: plan_target(heightfield, pixel_mm=1) planned the 4 mm grid, board=Board(100, 100, 40) the 300 x 200 board,
    each without a word."""
    with pytest.raises(TargetError) as error:
        plan_target(WAVES, planner="boolean", robot=None, **options)
    assert str(error.value) == message


def test_a_grid_and_board_that_agree_with_the_heightfield_are_taken():
    carving = plan_target(WAVES, planner="boolean", robot=None, pixel_mm=np.float32(4.0), board=WAVES.board,
                          guard=np.True_, progress=False)
    assert carving.plan.cuts and carving.target is WAVES
