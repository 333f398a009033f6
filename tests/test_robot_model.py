"""The IRB 1600 kinematics, the tool and the work object against independent computations."""

import numpy as np
import pinocchio as pin
import pytest

from robot_model import (BoardFrames, GougeTool, InverseKinematics, Robot, RobotModelError, WorkObject,
                         check_frames, check_joint_path)
from robot_model import closed_form
from robot_model.kinematics import MIN_MANIPULABILITY_M3
from robot_model.tolerances import TOLERANCES

# Joint origins (m) and axes typed in from ROS-Industrial's abb_irb1600_support xacros
# (irb1600_6_12_macro.xacro, irb1600_10_145_macro.xacro), independently of robot_model's template.
UPPER_ARM_M = {"irb1600-10-1.45": 0.700, "irb1600-6-1.2": 0.475}
AXES = np.eye(3)[[2, 1, 1, 0, 1, 0]]


def _origins(name):
    return [(0, 0, 0), (0.15, 0, 0.4865), (0, 0, UPPER_ARM_M[name]), (0.3, 0, 0), (0.3, 0, 0), (0.065, 0, 0)]


def _rotation(axis, angle):
    """Rodrigues' formula."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def _flange_by_hand(name, q):
    """tool0 in the base frame as a product of 4x4 homogeneous transforms."""
    transform = np.eye(4)
    for origin, axis, angle in zip(_origins(name), AXES, q):
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = _rotation(axis, angle), origin
        transform = transform @ step
    tool0 = np.eye(4)
    tool0[:3, :3] = _rotation(np.array([0.0, 1.0, 0.0]), np.pi / 2)
    return transform @ tool0


def _pose_error(a: pin.SE3, b: pin.SE3):
    return np.linalg.norm(a.translation - b.translation), np.linalg.norm(pin.log3(a.rotation.T @ b.rotation))


@pytest.fixture(scope="module")
def robot():
    return Robot.load("irb1600-10-1.45")


@pytest.mark.parametrize("name, z_mm", [("irb1600-10-1.45", 1186.5), ("irb1600-6-1.2", 961.5)])
def test_flange_at_zero_is_the_issue_oracle(name, z_mm):
    pose = Robot.load(name).flange_pose(np.zeros(6))
    np.testing.assert_allclose(pose.translation * 1000.0, [815.0, 0.0, z_mm], atol=1e-9)
    # ABB's flange frame at the calibration position: z forwards along the base's x, x down.
    np.testing.assert_allclose(pose.rotation[:, 2], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(pose.rotation[:, 0], [0, 0, -1], atol=1e-12)


@pytest.mark.parametrize("name", sorted(UPPER_ARM_M))
def test_forward_kinematics_matches_a_product_of_transforms(name):
    robot = Robot.load(name)
    limits = robot.joint_limits_rad
    rng = np.random.default_rng(7)
    for q in rng.uniform(limits[:, 0], limits[:, 1], size=(30, 6)):
        np.testing.assert_allclose(robot.flange_pose(q).homogeneous, _flange_by_hand(name, q), atol=1e-12,
                                   err_msg=f"q_rad = {q.tolist()}")


def test_limits_come_in_radians_and_a_controller_can_override_them(robot):
    np.testing.assert_allclose(np.degrees(robot.velocity_limits_rad_s), [180, 180, 185, 385, 400, 460])
    assert np.degrees(robot.joint_limits_rad[1]).tolist() == pytest.approx([-90.0, 120.0])
    assert np.all(robot.acceleration_limits_rad_s2 > 0)
    custom = Robot.load("irb1600-10-1.45",
                        limits={"joint_2": {"upper_deg": 150.0}, "joint_6": {"velocity_deg_s": 100}})
    assert np.degrees(custom.model.upperPositionLimit[1]) == pytest.approx(150.0)   # Pinocchio sees it too
    assert np.degrees(custom.velocity_limits_rad_s[5]) == pytest.approx(100.0)
    with pytest.raises(RobotModelError, match="joint 'axis_7'.*joint_1"):
        Robot.load("irb1600-10-1.45", limits={"axis_7": {"upper_deg": 1.0}})
    with pytest.raises(RobotModelError, match="field.*max_deg"):
        Robot.load("irb1600-10-1.45", limits={"joint_1": {"max_deg": 1.0}})
    with pytest.raises(RobotModelError, match="joint_1 lower_deg is 'x'; it must be a number"):
        Robot.load("irb1600-10-1.45", limits={"joint_1": {"lower_deg": "x"}})
    with pytest.raises(RobotModelError, match="joint_3 range is \\[10.0, 0.0\\]"):
        Robot.load("irb1600-10-1.45", limits={"joint_3": {"lower_deg": 10.0, "upper_deg": 0.0}})


def test_unknown_robot_is_refused_with_the_known_ones():
    with pytest.raises(RobotModelError, match="'irb2600'.*irb1600-10-1.45, irb1600-6-1.2"):
        Robot.load("irb2600")


def test_inverse_kinematics_round_trips_random_reachable_poses(robot):
    tool = GougeTool()
    solver = InverseKinematics(robot, tool)
    limits = np.radians(np.asarray(robot.variant.position_limits_deg) + (5.0, -5.0))
    rng = np.random.default_rng(11)
    for q_true in rng.uniform(limits[:, 0], limits[:, 1], size=(60, 6)):
        target = robot.flange_pose(q_true) * tool.flange_to_tcp()
        seed = q_true + rng.normal(0.0, 0.05, 6)
        result = solver.solve([target], q_seed_rad=seed)
        reproduce = f"q_true = {q_true.tolist()}, seed = {seed.tolist()}"
        assert result.is_success(), reproduce
        position, orientation = _pose_error(robot.flange_pose(result.q_rad[0]) * tool.flange_to_tcp(), target)
        assert position < TOLERANCES.ik_position_m and orientation < TOLERANCES.ik_orientation_rad, reproduce


def test_tcp_convention_puts_the_handle_behind_and_above_the_edge():
    tool, board = GougeTool(), WorkObject(origin_mm=(600.0, 0.0, 300.0), yaw_deg=0.0)
    heading, angle = np.radians(30.0), np.radians(25.0)
    tcp = BoardFrames(50.0, 40.0, 30.0, 25.0, 3.0).tcp_targets(board)[0]
    np.testing.assert_allclose(tcp.translation, [0.65, 0.04, 0.297], atol=1e-12)
    h = np.array([np.cos(heading), np.sin(heading), 0.0])
    flange = tcp * tool.flange_to_tcp().inverse()
    # The shaft runs back from the edge against the heading, rising at the tool angle.
    back = (flange.translation - tcp.translation) / np.linalg.norm(flange.translation - tcp.translation)
    np.testing.assert_allclose(back, -np.cos(angle) * h + [0, 0, np.sin(angle)], atol=1e-12)
    np.testing.assert_allclose(tcp.rotation[:, 0] @ [0, 0, 1], np.cos(angle), atol=1e-12)   # flute up


def test_work_object_round_trips_points():
    board = WorkObject(origin_mm=(700.0, 50.0, 120.0), yaw_deg=33.0)
    points = np.random.default_rng(3).uniform(-300, 300, size=(20, 3))
    np.testing.assert_allclose(board.to_board_mm(board.to_base_m(points)), points, atol=1e-9)
    np.testing.assert_allclose(board.to_base_m([[0.0, 0.0, 0.0]]), [[0.7, 0.05, 0.12]], atol=1e-15)
    along_x = board.to_base_m([[100.0, 0.0, 0.0]])[0] - [0.7, 0.05, 0.12]
    yaw = np.radians(33.0)
    np.testing.assert_allclose(along_x, 0.1 * np.array([np.cos(yaw), np.sin(yaw), 0.0]), atol=1e-15)


# The default work object suits the 10/1.45; docs/robot.md gives the 6/1.2's, which is closer and lower.
@pytest.mark.parametrize("name, workobject", [("irb1600-10-1.45", WorkObject()),
                                              ("irb1600-6-1.2", WorkObject((740.0, -150.0, -100.0), 90.0))])
def test_board_grid_is_reachable_at_the_work_object(name, workobject):
    robot = Robot.load(name)
    xs, ys = np.meshgrid(np.arange(0.0, 301.0, 50.0), np.arange(0.0, 201.0, 50.0))
    xs[1::2] = xs[1::2, ::-1]                       # a serpentine, so neighbouring frames are 50 mm apart
    for heading in (0.0, 90.0, 180.0, 270.0):
        for angle in (20.0, 40.0, 60.0):
            report = check_frames(BoardFrames(xs.ravel(), ys.ravel(), heading, angle, 3.0), robot,
                                  workobject=workobject)
            assert report.is_success(), f"heading {heading}, tool angle {angle}: {report.messages()}"
            assert np.all(report.manipulability >= MIN_MANIPULABILITY_M3)


def test_target_two_metres_away_is_reported_out_of_reach(robot):
    frames = BoardFrames([150.0, 2150.0], 100.0, 0.0, 30.0, 2.0)     # the second 2 m further along the board
    report = check_frames(frames, robot)
    assert report.ik.converged.tolist() == [True, False]
    assert report.failed_frames == [1]
    (issue,) = report.issues
    assert issue.check == "reach" and issue.value > issue.limit == pytest.approx(1300.0)
    assert issue.message.startswith("frame 1: out of reach") and "the arm reaches 1300 mm" in issue.message


def test_joint_limit_violations_name_the_joint_value_and_limit(robot):
    q = np.radians([[0, 10, 10, 0, 60, 0], [0, 10, 10, 0, 114.0, 0]])
    (issue,) = check_joint_path(robot, q).issues
    assert (issue.frame, issue.check, issue.joint) == (1, "joint_limit", "joint_5")
    assert issue.message == ("frame 1: joint_5 is 114.0 deg; it must be in [-113.0, 113.0] deg "
                             "(range -115.0 to 115.0 deg less a 2 deg margin)")
    # A controller's tighter range on joint 1 makes a board corner unsolvable, and says which joint stops it.
    tight = Robot.load("irb1600-10-1.45", limits={"joint_1": {"lower_deg": -2.0, "upper_deg": 2.0}})
    report = check_frames(BoardFrames(0.0, 0.0, 0.0, 40.0, 3.0), tight)
    assert [i.check for i in report.issues] == ["convergence"]
    assert "joint_1 at" in report.issues[0].message and "at the limit" in report.issues[0].message


def test_wrist_flips_are_detected_on_a_constructed_sequence(robot):
    q_deg = np.array([[0, 10, 10, 5, 40, 0], [0, 10, 10, 20, 35, 10], [0, 10, 10, 130, 35, 10],
                      [0, 10, 10, 130, 30, 10], [0, 10, 10, 130, -30, 10]])
    issues = [i for i in check_joint_path(robot, np.radians(q_deg)).issues if i.check == "wrist_flip"]
    assert [(i.frame, i.joint) for i in issues] == [(2, "joint_4"), (4, "joint_5")]
    assert "joint_4 moves +110.0 deg from frame 1" in issues[0].message


def test_wrist_singularity_is_below_the_threshold_and_reported(robot):
    singular = np.radians([10, 20, 10, 30, 0, 0])
    assert robot.manipulability(singular) < 1e-12 < MIN_MANIPULABILITY_M3
    assert robot.manipulability(np.radians([10, 20, 10, 30, 45, 0])) > MIN_MANIPULABILITY_M3
    (issue,) = check_joint_path(robot, singular).issues
    assert issue.check == "singularity" and "joint_5 is 0.0 deg; the wrist is singular" in issue.message


def test_bad_frames_are_refused_naming_the_frame():
    with pytest.raises(RobotModelError, match="tool_angle_deg in frame 1 is 95.0"):
        BoardFrames([0.0, 1.0], 0.0, 0.0, [30.0, 95.0], 1.0)
    plan_frames = [{"x_mm": 10, "y_mm": 20, "heading_deg": 0, "tool_angle_deg": 24, "depth_mm": 2.1,
                    "feed_mm_s": 12}]
    assert BoardFrames.from_plan(plan_frames).depth_mm.tolist() == [2.1]


def test_tooldata_carries_the_tcp_and_the_load():
    data = GougeTool(roll_deg=90.0).tooldata()
    assert data["trans_mm"] == (0.0, 0.0, 210.0) and data["mass_kg"] == 1.2
    assert data["rot_wxyz"] == pytest.approx((np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)))


@pytest.mark.parametrize("name", ["irb1600-10-1.45", "irb1600-6-1.2"])
def test_closed_form_solutions_reach_the_pose_and_include_the_joints_that_made_it(name):
    robot = Robot.load(name)
    limits = robot.joint_limits_rad
    q_true = np.random.default_rng(5).uniform(0.9 * limits[:, 0], 0.9 * limits[:, 1], size=(40, 6))
    poses = [_flange_by_hand(name, q) for q in q_true]
    solutions, _, _ = closed_form.joint_solutions(robot.variant.upper_arm_m, limits, [p[:3, :3] for p in poses],
                                                  [p[:3, 3] for p in poses])
    for q, pose, found in zip(q_true, poses, solutions):
        found = found[~np.isnan(found[:, 0])]
        assert np.abs(found - q).max(axis=1).min() < 1e-9, q.tolist()
        for candidate in found:
            assert np.all((candidate >= limits[:, 0]) & (candidate <= limits[:, 1]))
            np.testing.assert_allclose(_flange_by_hand(name, candidate), pose, atol=1e-9)


def test_closed_form_picks_the_joints_the_newton_steps_reach(robot, monkeypatch):
    # Cuts over the default board and over one pushed beyond reach, at steep and flat tool angles:
    # the closed-form choice must be the configuration the seeded Newton steps alone converge to.
    rng = np.random.default_rng(8)
    cuts = []
    for _ in range(24):
        start, heading = rng.uniform([-100.0, -100.0], [400.0, 300.0]), rng.uniform(-180.0, 180.0)
        along = np.arange(25) * 3.0
        cuts.append(BoardFrames(start[0] + along * np.cos(np.radians(heading)),
                                start[1] + along * np.sin(np.radians(heading)), heading,
                                rng.uniform(10.0, 70.0), rng.uniform(0.0, 5.0)))
    cells = (WorkObject(), WorkObject((1500.0, -150.0, 50.0), 0.0))
    direct = [check_frames(cut, robot, workobject=cell) for cell in cells for cut in cuts]
    monkeypatch.setattr(InverseKinematics, "_direct", lambda *args: None)
    newton = [check_frames(cut, robot, workobject=cell) for cell in cells for cut in cuts]
    read_off = sum((report.ik.converged & (report.ik.iterations == 0)).sum() for report in direct)
    assert read_off > 300   # most frames were read off the closed form, not iterated
    for fast, reference in zip(direct, newton):
        assert [(i.frame, i.check) for i in fast.issues] == [(i.frame, i.check) for i in reference.issues]
        both = fast.ik.converged & reference.ik.converged
        np.testing.assert_allclose(fast.q_rad[both], reference.q_rad[both], atol=1e-4)


@pytest.mark.parametrize("name", ["irb1600-10-1.45", "irb1600-6-1.2"])
def test_many_flange_poses_at_once_match_the_product_of_transforms(name):
    robot = Robot.load(name)
    q = np.random.default_rng(4).uniform(-3.0, 3.0, size=(30, 6))
    rotations, positions = robot.flange_poses(q)
    for k in range(len(q)):
        by_hand = _flange_by_hand(name, q[k])
        np.testing.assert_allclose(rotations[k], by_hand[:3, :3], atol=1e-12)
        np.testing.assert_allclose(positions[k], by_hand[:3, 3], atol=1e-12)


@pytest.mark.parametrize("make, message", [
    (lambda: GougeTool(roll_deg="0"), "tool roll_deg is '0', a str; it must be a finite number (degrees)"),
    (lambda: GougeTool(mass_kg=True), "tool mass_kg is True, a bool; it must be a finite number > 0 and "
     "<= 10 kg, the IRB 1600-10's rated payload"),
    (lambda: GougeTool(tcp_offset_mm="0,0,210"), "tool tcp_offset_mm is '0,0,210', a str; it must be 3 finite numbers (mm)"),
    (lambda: GougeTool(cog_mm=(0, None, 70)), "tool cog_mm[1] is None, a NoneType; it must be 3 finite numbers (mm)"),
    (lambda: WorkObject(yaw_deg="90"), "work object yaw_deg is '90', a str; it must be a finite number (degrees)"),
    (lambda: WorkObject(origin_mm=(1, 2)), "work object origin_mm is (1, 2); it must be 3 finite numbers (mm)")])
def test_tool_and_work_object_numbers_must_be_real_numbers(make, message):
    """Probe 10, T1 and S2 (issue 14): numpy's TypeError or ValueError came out of these; True was a 1 kg tool."""
    with pytest.raises(RobotModelError) as refused:
        make()
    assert str(refused.value) == message


def test_object_parameters_must_be_of_their_type():
    """Probe 10, T2 (issue 14): AttributeError or 'unhashable type' from inside kinematics.py and irb1600.py."""
    robot, frames = Robot.load("irb1600-10-1.45"), BoardFrames([150.0], 100.0, 0.0, 30.0, 2.0)
    calls = {
        "robot is 'irb1600-10-1.45', a str; it must be a robot_model.Robot (Robot.load(name) makes one)":
            lambda: check_frames(frames, "irb1600-10-1.45"),
        "tcp_targets[0] is array([[1., 0., 0., 0.], [0., 1., 0.,..., a ndarray; it must be a pinocchio.SE3 "
        "(pin.SE3(matrix) makes one from a 4x4)": lambda: InverseKinematics(robot).solve([np.eye(4)]),
        "robot name is ['irb1600-10-1.45'], a list; it must be a str, one of irb1600-10-1.45, irb1600-6-1.2":
            lambda: Robot.load(["irb1600-10-1.45"]),
        "robot limits is 'x', a str; it must be a mapping of joint name to limit fields, "
        "e.g. {'joint_2': {'upper_deg': 150}}": lambda: Robot.load("irb1600-10-1.45", limits="x"),
        "robot limits for joint_2 is 150, an int; it must be a mapping of limit fields, e.g. {'upper_deg': 150}":
            lambda: Robot.load("irb1600-10-1.45", limits={"joint_2": 150})}
    for message, call in calls.items():
        with pytest.raises(RobotModelError) as refused:
            call()
        assert str(refused.value) == message


def test_array_shapes_and_contents_are_checked_where_given():
    """Probe 10, T3 (issue 14): Pinocchio's C++ file path, numpy's broadcast or float() errors and a bare
    KeyError came out of these."""
    robot, frames = Robot.load("irb1600-10-1.45"), BoardFrames([150.0], 100.0, 0.0, 30.0, 2.0)
    calls = {
        "q_rad has shape (5, 5); it must have shape (N, 6), one row of 6 joint angles (rad) per frame":
            lambda: check_joint_path(robot, np.zeros((5, 5))),
        "q_seed_rad has shape (3,); it must have shape (6,), one angle per joint (rad)":
            lambda: check_frames(frames, robot, q_seed_rad=np.zeros(3)),
        "x_mm is 'a', a str; it must be a number or an array of numbers (mm or degrees)":
            lambda: BoardFrames("a", 1, 0, 30, 2),
        "frame 0 of the plan has no y_mm; every frame needs x_mm, y_mm, heading_deg, tool_angle_deg, depth_mm":
            lambda: BoardFrames.from_plan([{"x_mm": 1}])}
    for message, call in calls.items():
        with pytest.raises(RobotModelError) as refused:
            call()
        assert str(refused.value) == message


def test_a_tool_needs_a_gouge():
    """Probe 10, S4 (issue 14): GougeTool(gouge=None) was taken, a tool without a blade."""
    with pytest.raises(RobotModelError, match=r"^tool gouge is None, a NoneType; it must be a robot_model.Gouge$"):
        GougeTool(gouge=None)


def test_solver_settings_and_solved_flags_are_checked():
    """Probe 10, S6 (issue 14): max_iterations=-1 was taken, and a `solved` of 1 entry for 3 frames left
    frames 1 and 2 unchecked without a word."""
    robot = Robot.load("irb1600-10-1.45")
    calls = {
        "max_iterations is -1; it must be a whole number >= 0 (Newton steps per seed)":
            lambda: InverseKinematics(robot, max_iterations=-1),
        "max_iterations is 1.5, a float; it must be a whole number >= 0 (Newton steps per seed)":
            lambda: InverseKinematics(robot, max_iterations=1.5),
        "damping is -1.0; it must be a finite number > 0": lambda: InverseKinematics(robot, damping=-1.0),
        "solved has shape (1,) for 3 frames; it must have shape (3,), one flag per frame":
            lambda: check_joint_path(robot, np.zeros((3, 6)), solved=[True])}
    for message, call in calls.items():
        with pytest.raises(RobotModelError) as refused:
            call()
        assert str(refused.value) == message


def test_a_tool_heavier_than_the_largest_rated_payload_is_refused():
    """Probe 10, S3 (issue 14): GougeTool(mass_kg=1200), 1.2 kg in grams, was taken."""
    with pytest.raises(RobotModelError, match=r"^tool mass_kg is 1200; it must be > 0 and <= 10 kg, the IRB "
                                              r"1600-10's rated payload \(a mass in grams\?\)$"):
        GougeTool(mass_kg=1200)


def test_a_work_object_out_of_any_cell_is_refused():
    """Probe 10, S3 (issue 14): WorkObject(origin_mm=(1e9, 0, 0)), 1000 km from the robot, was taken; a plan
    holding it is refused (planner.plan_checks), and now the work object is, by the same bound."""
    with pytest.raises(RobotModelError, match=r"^work object origin_mm\[0\] is 1000000000.0; it must be a number in "
                                              r"\[-10000, 10000\] mm \(as a plan's and --board-origin-mm\)$"):
        WorkObject(origin_mm=(1e9, 0, 0))
