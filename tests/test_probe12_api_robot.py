"""The twelfth probe's Python API findings in robot_model (issue 14): joint angles, points and poses refused
where they are given, in one line naming the joint or field, the value and the limit, not passed to
Pinocchio or numpy (their own errors) or taken (a NaN pose, degrees read as radians)."""

import numpy as np
import pytest

from robot_model import InverseKinematics, Robot
from robot_model.errors import RobotModelError
from robot_model.irb1600 import TURN_RAD

ROBOT = Robot.load("irb1600-10-1.45")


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
    from robot_model import BoardFrames, WorkObject

    frames = BoardFrames(x_mm=[100.0, 110.0], y_mm=100.0, heading_deg=0.0, tool_angle_deg=30.0, depth_mm=2.0)
    assert InverseKinematics(ROBOT).solve(frames.tcp_targets(WorkObject())).is_success()
