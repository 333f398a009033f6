"""The tenth probe's leftovers in the Python API (issue 14): values in the wrong unit, or no value at all,
taken without a word. Each case is the probe's input; the shipped defaults still pass."""

import numpy as np
import pytest

from planner.cli import ranges
from planner.errors import PlannerError
from planner.passes import MIN_CUT_FLOOR_MM, PassSettings
from robot_model import BoardFrames, GougeTool
from robot_model.errors import RobotModelError
from robot_model.gouge import DEFAULT_GOUGE, Gouge


def test_a_tcp_offset_in_metres_is_refused_naming_the_gouges_width():
    """S3: GougeTool(tcp_offset_mm=(0, 0, 0.21)), 210 mm in metres, was a 0.21 mm TCP."""
    with pytest.raises(RobotModelError) as error:
        GougeTool(tcp_offset_mm=(0, 0, 0.21))
    assert str(error.value) == (
        "tool tcp_offset_mm is (0.0, 0.0, 0.21), 0.21 mm from the flange; it must be at least 20 mm from it, the "
        "width of its gouge 'gouge-9-20': with less blade out of the holder than the edge is wide, the holder would "
        "enter the groove the edge cuts (an offset in metres?)")


def test_the_tcp_floor_follows_the_gouge_and_passes_the_default_tool():
    assert GougeTool().tcp_offset_mm == (0.0, 0.0, 210.0)
    narrow = Gouge.sweep9(6.0)
    assert GougeTool(gouge=narrow, tcp_offset_mm=(0.0, 0.0, 6.0)).gouge is narrow
    with pytest.raises(RobotModelError, match="at least 6 mm from it"):
        GougeTool(gouge=narrow, tcp_offset_mm=(3.0, 0.0, 5.0))


def test_a_min_cut_in_metres_is_refused_by_its_floor():
    """S3: PassSettings(min_cut_mm=0.015), 15 mm in metres, was a 15 um shortest cut."""
    with pytest.raises(PlannerError) as error:
        PassSettings(min_cut_mm=0.015)
    assert str(error.value) == ("pass setting min_cut_mm is 0.015 mm; it must be >= 1 mm, as long as the narrowest "
                                "carving gouge is wide: no gouge takes a shorter chip (a length in metres?)")
    assert PassSettings().min_cut_mm == 15.0 and PassSettings(min_cut_mm=MIN_CUT_FLOOR_MM).min_cut_mm == 1.0


def test_carve_plans_min_cut_range_is_the_settings_own():
    assert ranges.MIN_CUT_MM.low == MIN_CUT_FLOOR_MM and not ranges.MIN_CUT_MM.above
    assert ranges.MIN_CUT_MM("1") == 1.0


def test_board_frames_with_no_frames_are_refused():
    """S6: BoardFrames([], [], [], [], []) was taken as a cut of 0 frames."""
    message = ("BoardFrames has 0 frames (every field is empty); it needs at least 1 frame, a pose of the edge on "
               "the board")
    with pytest.raises(RobotModelError) as error:
        BoardFrames([], [], [], [], [])
    assert str(error.value) == message
    with pytest.raises(RobotModelError, match="0 frames"):
        BoardFrames.from_plan([])
    assert len(BoardFrames(50.0, 40.0, 30.0, 25.0, 3.0)) == 1   # one pose: an approach, a retract


@pytest.mark.parametrize("method", ["width_at_depth", "section_area_mm2", "engaged_edge_mm"])
@pytest.mark.parametrize("depth, shown", [(float("nan"), " is nan"), ([1.0, float("inf")], "[1] is inf"),
                                          (np.array([[1.0, -np.inf]]), "[0][1] is -inf")])
def test_a_depth_that_is_not_finite_is_refused_not_answered_nan(method, depth, shown):
    """Probe 10's leftover: Gouge.width_at_depth(nan) returned nan."""
    with pytest.raises(RobotModelError) as error:
        getattr(DEFAULT_GOUGE, method)(depth)
    assert str(error.value) == f"gouge depth_mm{shown}; it must be a finite number (mm)"


def test_depths_that_are_not_numbers_are_refused_by_type():
    with pytest.raises(RobotModelError, match="gouge depth_mm is 'a', a str"):
        DEFAULT_GOUGE.width_at_depth("a")
    assert float(DEFAULT_GOUGE.width_at_depth(10.0)) == 20.0
    np.testing.assert_allclose(DEFAULT_GOUGE.width_at_depth([0.0, 10.0, 30.0]), [0.0, 20.0, 20.0])
