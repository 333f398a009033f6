"""Air moves between cuts of very different headings: written (no longer refused), accepted by the
checker and rapidchecker, clear of the board by the margin all the way, and timed.

Oracles independent of the writer's own check: the tool's lowest point along every written move by
forward kinematics of the joint path at ten times the writer's density (a MoveJ is the straight
line in joint space; a MoveL between targets of one orientation is a pure translation, lowest at
an end); the joint angles against the robtargets read back from the file; the timing's legs
against the written via targets.
"""

import re
import warnings

import numpy as np
import pinocchio as pin
import pytest

from planner.errors import PlannerError
from planner.motion import MotionLimits, check_motion, time_plan
from planner.motion.clearance import joint_move_clearance
from planner.motion.transfer import TransferSettings
from planner.plan import Cut, Plan
from planner.rapid.checker import check_rapid
from planner.rapid.data import typed
from planner.rapid.reader import read_program
from planner.rapid.writer import RapidSettings, write_rapid
from robot_model import GougeTool, Robot, WorkObject

with warnings.catch_warnings():   # rapidchecker calls pyparsing's deprecated names
    warnings.simplefilter("ignore", DeprecationWarning)
    from rapidchecker.check import check_format

ROBOT, TOOL, BOARD = Robot.load("irb1600-10-1.45"), GougeTool(), WorkObject()
MARGIN_MM = TransferSettings().margin_mm
PLAN_BOARD = {"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0, "grain_direction_deg": 0.0,
              "species": "lime"}
_MOVE = re.compile(r"^\s*(MoveJ|MoveL) (\w+), (\w+), (\w+), tGouge", re.MULTILINE)


def groove(cut_id, x_mm, y_mm, heading_deg):
    c, s = np.cos(np.radians(heading_deg)), np.sin(np.radians(heading_deg))
    return Cut(cut_id, 0, tuple({"x_mm": x_mm + 10.0 * k * c, "y_mm": y_mm + 10.0 * k * s, "heading_deg": heading_deg,
                                 "s_mm": 10.0 * k, "grain_angle_deg": 0.0, "tool_angle_deg": 30.0, "depth_mm": 1.5,
                                 "feed_mm_s": 15.0, "target_length_mm": 40.0} for k in range(4)))


PLANS = {
    # far apart, heading opposite ways: the wrist turns half round on the way
    "there_and_back": (groove("there", 40.0, 40.0, 0.0), groove("back", 260.0, 160.0, 180.0)),
    # four directions, as a reconstructed panel's grooves run
    "four_ways": (groove("south", 40.0, 160.0, 270.0), groove("north", 260.0, 40.0, 90.0),
                  groove("east", 40.0, 40.0, 0.0), groove("west", 260.0, 160.0, 180.0),
                  groove("east-2", 150.0, 100.0, 0.0)),
}
REFUSED_BEFORE = {"there_and_back": [1], "four_ways": [2, 3, 4]}   # cuts whose plain MoveJ in dips below z = 0


def tool_heights_mm(q_rad) -> np.ndarray:
    """Heights over the board of the TCP, the edge's wing tips and the flange, shape (K, 4) in mm."""
    half, sagitta = TOOL.gouge.width_mm / 2.0, TOOL.gouge.wing_depth_mm
    in_tcp_m = np.array([[0.0, 0.0, 0.0], [sagitta, -half, 0.0], [sagitta, half, 0.0]]) / 1000.0
    heights = []
    for q in np.atleast_2d(q_rad):
        flange = ROBOT.flange_pose(q)
        tcp = flange * TOOL.flange_to_tcp()
        points = [tcp.act(p) for p in in_tcp_m] + [flange.translation]
        heights.append(BOARD.to_board_mm(np.array(points))[:, 2])
    return np.array(heights)


def dense_joint_move_mm(q_from, q_to, step_deg=0.05) -> float:
    """The lowest point of the tool on the straight joint line, sampled every ``step_deg`` of the widest joint."""
    n = max(64, int(np.ceil(np.degrees(np.abs(q_to - q_from).max()) / step_deg)))
    return float(tool_heights_mm(q_from + np.linspace(0.0, 1.0, n + 1)[:, None] * (q_to - q_from)).min())


def pose_in_board(q) -> pin.SE3:
    return BOARD.pose().actInv(ROBOT.flange_pose(q) * TOOL.flange_to_tcp())


@pytest.fixture(scope="module", params=sorted(PLANS))
def written(request, tmp_path_factory):
    plan = Plan(PLAN_BOARD, {"name": "gouge-9-20", "width_mm": 20.0, "radius_mm": 10.0}, PLANS[request.param])
    path = tmp_path_factory.mktemp(request.param) / f"{request.param}.mod"
    return request.param, plan, write_rapid(plan, path), path


def test_the_plain_joint_move_between_the_cuts_dips_into_the_board(written):
    name, _, program, _ = written
    for k in REFUSED_BEFORE[name]:   # what carve rapid refused: a MoveJ taking the TCP below the board's top
        before, after = program.cuts[k - 1], program.cuts[k]
        assert dense_joint_move_mm(before.q_rad[-1], after.q_rad[0]) < 0.0
        assert [via.role for via in after.entry] in (["lift", "over"], ["lift", "via", "over"])


def test_the_writers_sampling_finds_the_lowest_point_within_half_a_millimetre(written):
    program = written[2]
    for before, after in zip(program.cuts, program.cuts[1:]):
        q_from, q_to = before.q_rad[-1], after.q_rad[0]
        coarse = joint_move_clearance(ROBOT, TOOL, BOARD, q_from, q_to)
        # the grids differ, so the denser may miss the coarse one's lowest sample by a hair
        assert coarse.lowest_mm - 0.5 <= dense_joint_move_mm(q_from, q_to) <= coarse.lowest_mm + 1e-3


@pytest.mark.filterwarnings("ignore::DeprecationWarning")   # rapidchecker's use of pyparsing
def test_the_program_is_written_and_check_rapid_accepts_it(written):
    name, plan, program, path = written
    assert all(check_format(text) == [] for text in program.modules)
    report = check_rapid(path)
    assert report.is_success(), report.summary()
    n_vias = sum(len(cut.entry) for cut in program.cuts)
    assert n_vias >= 2 * len(REFUSED_BEFORE[name])
    assert report.n_moves == report.n_robtargets == sum(len(cut.frames) + 2 for cut in plan.cuts) + n_vias
    if name == "four_ways":
        assert any(via.role == "via" for cut in program.cuts for via in cut.entry)


def test_via_targets_are_air_moves_that_stop_only_where_cuts_start_and_end(written):
    _, _, program, path = written
    moves = _MOVE.findall(path.read_text())
    for k, cut in enumerate(program.cuts):
        prefix = f"c{k + 1:04d}_"
        mine = [move for move in moves if move[1].startswith(prefix)]
        entry = [(via.instruction, prefix + via.role, "vAir", RapidSettings().air_zone) for via in cut.entry]
        approach = ("MoveL" if cut.entry else "MoveJ", prefix + "app", "vAir", "fine")
        assert [tuple(move) for move in mine[:len(entry) + 1]] == entry + [approach]
        assert mine[-1][1:] == (prefix + "ret", mine[-1][2], "fine")


def test_every_air_move_between_cuts_keeps_the_tool_over_the_board_by_the_margin(written):
    _, _, program, path = written
    read = {d.name: typed(d) for module in read_program(path) for d in module.declarations if d.type == "robtarget"}
    for k in range(1, len(program.cuts)):
        before, after = program.cuts[k - 1], program.cuts[k]
        names = [f"c{k:04d}_ret"] + [f"c{k + 1:04d}_{via.role}" for via in after.entry] + [f"c{k + 1:04d}_app"]
        q = [before.q_rad[-1]] + [via.q_rad for via in after.entry] + [after.q_rad[0]]
        instructions = [via.instruction for via in after.entry] + ["MoveL" if after.entry else "MoveJ"]
        for name, joints in zip(names, q):   # the joint path is the written one
            target, pose = read[name], pose_in_board(joints)
            np.testing.assert_allclose(target.trans_mm, pose.translation * 1000.0, atol=0.01)
            np.testing.assert_allclose(pin.Quaternion(*target.rot_wxyz).toRotationMatrix(), pose.rotation, atol=1e-6)
        for instruction, (a, b), (qa, qb) in zip(instructions, zip(names, names[1:]), zip(q, q[1:])):
            if instruction == "MoveJ":
                assert dense_joint_move_mm(qa, qb) >= MARGIN_MM, (a, b)
            else:   # a MoveL at one orientation, straight up or down: lowest at an end
                np.testing.assert_allclose(read[a].rot_wxyz, read[b].rot_wxyz, atol=1e-8)
                np.testing.assert_allclose(read[a].trans_mm[:2], read[b].trans_mm[:2], atol=1e-3)
                assert tool_heights_mm(np.array([qa, qb])).min() >= MARGIN_MM, (a, b)
        if after.entry:   # straight up and down: the arm keeps its configuration
            assert after.entry[0].robconf == before.robconf[-1] and after.entry[-1].robconf == after.robconf[0]


def test_the_cycle_time_includes_the_via_moves(written):
    _, plan, program, _ = written
    timing = time_plan(plan)
    assert timing.is_success(), timing.problems
    expected = []
    for k, cut in enumerate(program.cuts):
        if k:
            expected += (["lift"] + ["transfer"] * (len(cut.entry) - 1) + ["lower"]) if cut.entry else ["transfer"]
        expected += ["approach", "retract"]
    assert [move.kind for move in timing.moves] == expected
    between = [move for move in timing.moves if move.kind in ("lift", "transfer", "lower")]
    ends = [q for cut in program.cuts[1:] for q in [via.q_rad for via in cut.entry] + [cut.q_rad[0]]]
    assert len(between) == len(ends)
    limits = MotionLimits.of(ROBOT)
    for leg, q_end in zip(between, ends):   # each leg from rest to rest, to the state the program moves to
        np.testing.assert_allclose(leg.trajectory.at_time(leg.duration_s)[0], q_end, atol=1e-5)
        t = np.linspace(0.0, leg.duration_s, 401)
        q = np.array([leg.trajectory.at_time(s)[0] for s in t])
        assert leg.duration_s > 0.0 and check_motion(t, q, limits).is_success()
        # ruckig's path is the straight joint line the writer checked every 0.5 deg: within 1 mm of it
        assert tool_heights_mm(q).min() >= MARGIN_MM - 1.0
    assert timing.air_s == pytest.approx(sum(move.duration_s for move in timing.moves))
    assert timing.total_s == pytest.approx(timing.cutting_s + timing.air_s)


@pytest.mark.parametrize("settings, message", [
    (dict(clearance_mm=10.0), "clearance_mm is 10.0; it must be > the transfer margin_mm, 10 mm"),
    (dict(air_zone="z100"), "air_zone is 'z100'; its radius must be < 80 mm"),
    (dict(air_zone="z7"), "air_zone is 'z7'; choose one of"),
    (dict(transfer=TransferSettings(height_mm=15.0)), "height_mm is 15.0; it must be > RAPID setting clearance_mm"),
])
def test_bad_transfer_settings_are_refused_naming_the_setting(settings, message):
    with pytest.raises(PlannerError, match=re.escape(message)):
        RapidSettings(**settings)


def test_transfer_heights_rise_to_the_limit_and_a_bad_limit_is_refused():
    assert TransferSettings(height_mm=100.0, height_step_mm=80.0, max_height_mm=300.0).heights_mm().tolist() == [
        100.0, 180.0, 260.0, 300.0]
    with pytest.raises(PlannerError, match=r"max_height_mm is 50.0; it must be >= height_mm, 100.0 mm"):
        TransferSettings(max_height_mm=50.0)
