"""The twelfth probe's Python API findings in robot_model (issue 14): joint angles, points and poses refused
where they are given, in one line naming the joint or field, the value and the limit, not passed to
Pinocchio or numpy (their own errors) or taken (a NaN pose, degrees read as radians)."""

import numpy as np
import pytest

from planner.cli import ranges
from planner.rapid.payload import MAX_TOOL_COG_MM
from robot_model import BoardFrames, GougeTool, InverseKinematics, Robot, WorkObject
from robot_model.errors import RobotModelError
from robot_model.irb1600 import TURN_RAD
from robot_model.tool import MAX_COG_MM
from robot_model.workobject import MAX_YAW_DEG
from targets.board import Board
from targets.errors import TargetError

ROBOT = Robot.load("irb1600-10-1.45")
FRAME = {"x_mm": 10.0, "y_mm": 0.0, "heading_deg": 0.0, "tool_angle_deg": 30.0, "depth_mm": 1.0}


@pytest.mark.parametrize("q, message", [
    ([0, 0, 0, 0, 0], "q_rad has shape (5,); it must have shape (6,), one angle per joint (rad)"),
    (np.zeros((2, 6)), "q_rad has shape (2, 6); it must have shape (6,), one angle per joint (rad)"),
    ("000000", "q_rad is '000000', a str; it must be an array of shape (6,), one angle per joint (rad)"),
    (["0"] * 6, "q_rad holds an array of dtype <U1; it must be an array of shape (6,), one angle per joint (rad)"),
    ([np.nan] * 6, "q_rad joint_1 is nan; it must be a finite angle (rad)"),
    ([0, 0, 0, np.inf, 0, 0], "q_rad joint_4 is inf; it must be a finite angle (rad)"),
    ([0, 90, 0, 0, 0, 0], "q_rad joint_2 is 90 rad (5157 deg); it must be within one turn of its range, -90 to 120 "
                          "deg, in radians ([-7.854, 8.378] rad; degrees given for radians?)"),
])
@pytest.mark.parametrize("method", ["flange_pose", "flange_pose_and_jacobian", "manipulability"])
def test_joint_angles_are_refused_naming_the_joint_value_and_range(method, q, message):
    """T: flange_pose of 5 joints, a 2-D array or a str raised Pinocchio's C++ and Boost errors; S: a NaN pose,
    a pose at 90 rad (degrees given), manipulability of inf (nan) and of strings (0.0)."""
    with pytest.raises(RobotModelError) as error:
        getattr(ROBOT, method)(q)
    assert str(error.value) == message


def test_angles_outside_a_range_but_within_a_turn_are_still_evaluated():
    """check_joint_path reports a joint past its range, so the kinematics must evaluate it: only an angle more
    than a turn past the range is refused."""
    upper = ROBOT.joint_limits_rad[:, 1]
    assert np.isfinite(ROBOT.manipulability(upper + 0.5))
    just_inside = np.zeros(6)
    just_inside[5] = upper[5] + TURN_RAD - 1e-9
    ROBOT.flange_pose(just_inside)
    just_inside[5] += 2e-9
    with pytest.raises(RobotModelError, match="q_rad joint_6 is 13.2645 rad"):
        ROBOT.flange_pose(just_inside)
    np.testing.assert_allclose(ROBOT.flange_pose([0, 0, 0, 0, 0, 0]).translation, [0.815, 0.0, 1.1865])
    np.testing.assert_allclose(ROBOT.flange_pose(np.zeros(6, np.float32)).translation, [0.815, 0.0, 1.1865])


def test_inverse_kinematics_still_solves_the_default_cell():
    frames = BoardFrames(x_mm=[100.0, 110.0], y_mm=100.0, heading_deg=0.0, tool_angle_deg=30.0, depth_mm=2.0)
    assert InverseKinematics(ROBOT).solve(frames.tcp_targets(WorkObject())).is_success()


@pytest.mark.parametrize("call, message", [
    (lambda: WorkObject().to_base_m([1, 2]),
     "points_mm has shape (2,); it must have shape (N, 3), one x, y, z per point (mm), or (3,) for one point"),
    (lambda: WorkObject().to_base_m(np.zeros((2, 2, 3))),
     "points_mm has shape (2, 2, 3); it must have shape (N, 3), one x, y, z per point (mm), or (3,) for one point"),
    (lambda: WorkObject().to_base_m([[0, 0, 0], [np.nan, 0, 0]]), "points_mm point 1 x is nan; it must be a finite "
                                                                   "number (mm)"),
    (lambda: WorkObject().to_board_mm("abc"), "points_m is 'abc', a str; it must be an array of shape (N, 3), one x, "
                                              "y, z per point (m), or (3,) for one point"),
])
def test_work_object_points_are_refused_by_shape_and_finiteness(call, message):
    """T: to_base_m([1, 2]) raised numpy's matmul ValueError; S: a NaN point gave a NaN point."""
    with pytest.raises(RobotModelError) as error:
        call()
    assert str(error.value) == message


def test_work_object_points_of_the_usual_shapes_still_convert():
    board = WorkObject(origin_mm=(600.0, -150.0, 300.0), yaw_deg=0.0)
    np.testing.assert_allclose(board.to_base_m([[100.0, 50.0, -3.0]]), [[0.7, -0.1, 0.297]])
    np.testing.assert_allclose(board.to_base_m([100.0, 50.0, -3.0]), [0.7, -0.1, 0.297])
    assert board.to_base_m(np.zeros((0, 3))).shape == (0, 3)


def test_a_work_object_yaw_beyond_a_turn_is_refused():
    """S: WorkObject(yaw_deg=1e12) was taken (a plan's work object and --board-yaw-deg hold [-360, 360])."""
    with pytest.raises(RobotModelError) as error:
        WorkObject(yaw_deg=1e12)
    assert str(error.value) == ("work object yaw_deg is 1000000000000.0; it must be in [-360, 360] degrees, one turn "
                                "either way (as a plan's work object)")
    assert WorkObject(yaw_deg=-360.0).yaw_deg == -360.0 and WorkObject().yaw_deg == 90.0
    assert ranges.ANGLE_DEG.low == -MAX_YAW_DEG and ranges.ANGLE_DEG.high == MAX_YAW_DEG


@pytest.mark.parametrize("frames, message", [
    ([{"x_mm": "1", "y_mm": 0, "heading_deg": 0, "tool_angle_deg": 30, "depth_mm": 1}],
     "x_mm of frame 0 of the plan is '1', a str; it must be a finite number (mm or degrees)"),
    ([dict(FRAME), dict(FRAME, depth_mm=float("nan"))],
     "depth_mm of frame 1 of the plan is nan; it must be a finite number (mm or degrees)"),
    ("abc", "frames is 'abc', a str; it must be a tuple or list of frame dicts, e.g. ({'x_mm': 0.0, 'y_mm': 0.0, "
            "'heading_deg': 0.0, 'tool_angle_deg': 30.0, 'depth_mm': 1.0},)"),
])
def test_board_frames_from_a_plan_take_numbers_only(frames, message):
    """S: BoardFrames.from_plan read x_mm '1' as 1.0 (a plan file holding "x_mm": "1" is refused)."""
    with pytest.raises(RobotModelError) as error:
        BoardFrames.from_plan(frames)
    assert str(error.value) == message
    assert BoardFrames.from_plan([FRAME, dict(FRAME, x_mm=np.float32(2.0))]).x_mm.tolist() == [10.0, 2.0]


@pytest.mark.parametrize("heading, message", [
    (float("nan"), "heading_deg is nan; it must be a finite number (degrees)"),
    ([0.0, float("inf")], "heading_deg[1] is inf; it must be a finite number (degrees)"),
    ("0", "heading_deg is '0', a str; it must be a finite number or array of numbers (degrees)"),
])
def test_a_boards_grain_angle_takes_finite_headings_only(heading, message):
    """S: Board().grain_angle_deg(nan) was nan, of '0' 0.0."""
    with pytest.raises(TargetError) as error:
        Board().grain_angle_deg(heading)
    assert str(error.value) == message
    assert float(Board(grain_direction_deg=90).grain_angle_deg(0.0)) == 90.0
    assert Board().grain_angle_deg(np.array([0, 270])).tolist() == [0.0, 90.0]


def test_a_tool_centre_of_gravity_far_from_the_flange_is_refused_as_check_rapid_refuses_it():
    """S: GougeTool(cog_mm=(0, 0, 50000)), 50 m from the flange, went into RAPID's tooldata load."""
    with pytest.raises(RobotModelError) as error:
        GougeTool(cog_mm=(0, 0, 50000))
    assert str(error.value) == (
        "tool cog_mm is (0.0, 0.0, 50000.0), 50000 mm from the flange; it must be within 1000 mm of it (a "
        "plausibility bound: ABB's load diagram allows less payload the farther out it lies, and the 1.45 m arm "
        "carries no tool a metre long)")
    assert MAX_COG_MM == MAX_TOOL_COG_MM
    assert GougeTool(cog_mm=(0.0, 0.0, MAX_COG_MM)).cog_mm[2] == MAX_COG_MM
    assert GougeTool().cog_mm == (0.0, 0.0, 70.0)


def test_an_inverse_kinematics_seed_in_degrees_is_refused_naming_the_joint():
    """S (beside flange_pose's): ik.solve(..., q_seed_rad=[0, 90, 0, 0, 0, 0]) clamped 90 rad to the range and
    solved from there."""
    target = [ROBOT.flange_pose(np.zeros(6)) * GougeTool().flange_to_tcp()]
    with pytest.raises(RobotModelError) as error:
        InverseKinematics(ROBOT).solve(target, q_seed_rad=[0, 90, 0, 0, 0, 0])
    assert str(error.value).startswith("q_seed_rad joint_2 is 90 rad (5157 deg); it must be within one turn of its "
                                       "range, -90 to 120 deg")
    with pytest.raises(RobotModelError, match=r"^q_seed_rad joint_1 is nan; it must be a finite angle \(rad\)$"):
        InverseKinematics(ROBOT).solve(target, q_seed_rad=[np.nan] * 6)
    assert InverseKinematics(ROBOT).solve(target, q_seed_rad=[0.0, 0.1, 0.0, 0.0, 0.3, 0.0]).is_success()
