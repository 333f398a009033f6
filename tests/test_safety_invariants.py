"""Safety of what reaches the robot, as invariants over seeded random targets, bundles and plans.

Whatever the plan, a RAPID program that is written at all has
- every robtarget solved within the joint ranges less their margin, and the solved joints, put
  through forward kinematics, land on the robtarget (an oracle apart from the inverse kinematics);
- no move faster than its frame's planned feed, nor than the tool-speed limit, read from the
  module's own text;
- no name or string made from what a user wrote: cut ids, plan notes, species, tool and planner
  names and the file's name reach the module only through ``identifier`` and ``comment_text``;
- and it passes ``check_rapid`` against the plan.
A learned plan, on a random target with the shipped bundle or one whose nets were perturbed,
predicts success with the classifier margin at every frame for every ensemble member (the margin
0 where the notes say the stroke was relaxed), recomputed here with the numpy forward pass.

Then ``carve check-rapid`` must catch each fault planted in a written module: a target out of
reach, a joint beyond its range, a speed over the tool-speed limit or over the planned feed, an
injected instruction, statement or string, and an identifier that is too long or reserved.
"""

import contextlib
import dataclasses
import io
import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from nets.bundle import ModelBundle
from nets.default_bundle import DEFAULT_BUNDLE_DIR
from planner.cli import main
from planner.errors import PlannerError
from planner.panel import PanelSettings, plan_panel
from planner.plan import Cut, Plan
from planner.rapid.checker import check_rapid
from planner.rapid.reader import parse_module
from planner.rapid.writer import DEFAULT_ROBOT, ISO_REDUCED_SPEED_MM_S, write_rapid
from planner.reachability import RobotCell
from planner.stroke.constraints import ClassifierMargin
from robot_model import GougeTool, Robot, WorkObject
from robot_model.gouge import DEFAULT_GOUGE
from robot_model.kinematics import JOINT_MARGIN_DEG
from targets.board import Board
from targets.carving import Stroke, carve
from targets.heightfield import Heightfield

ROBOT = Robot.load(DEFAULT_ROBOT)
CELL = RobotCell(ROBOT)
#: How closely the solved joints must put the TCP on its robtarget (m, and rotation-matrix entries).
POSE_TOLERANCE = 1e-6
#: How far below the classifier margin a member's logit may end: IPOPT's constraint tolerance (1e-4 on
#: the sigmoid of the logit less the margin), with room.
LOGIT_TOLERANCE = 1e-3
SPEED_TOLERANCE_MM_S = 1e-6
SPEEDDATA = re.compile(r"CONST speeddata (\w+) := \[([^,\]]+),")
MOVE_L = re.compile(r"MoveL (c(\d+)_(\d+|ret)), (\w+),")
WRITTEN_NAME = re.compile(r"tGouge|wBoard|vAir|vFeed\d+_\d|c\d+_(\d+|app|ret)|Cut\d+|Part\d+|main")


def random_target(seed: int) -> Heightfield:
    """A few gouge scoops of random heading, length and depth on an 80 x 60 mm board whose grain runs anywhere."""
    rng = np.random.default_rng(seed)
    board = Board(80.0, 60.0, 30.0, grain_direction_deg=float(rng.uniform(0.0, 360.0)))
    strokes = []
    for k in range(int(rng.integers(2, 4))):
        heading, length = rng.uniform(0.0, 2.0 * np.pi), rng.uniform(15.0, 30.0)
        s = np.linspace(0.0, length, 12)
        x = np.clip(rng.uniform(20.0, 60.0) + np.cos(heading) * (s - length / 2), 5.0, 75.0)
        y = np.clip(rng.uniform(20.0, 40.0) + np.sin(heading) * (s - length / 2), 5.0, 55.0)
        # flat-bottomed, so that most frames are deeper than the shallowest cut the nets know; sin(pi) is -1e-16
        depth = rng.uniform(0.8, 2.5) * np.clip(np.sin(np.pi * s / length), 0.0, None) ** 0.3
        strokes.append(Stroke.of_gouge(x, y, depth, DEFAULT_GOUGE, name=f"scoop-{k}"))
    return carve(Heightfield.flat(board, 1.0), strokes)


def random_bundle(seed: int) -> ModelBundle:
    """The shipped bundle (seed 0), or it with every classifier member's weights scaled by up to 10 % at
    random and its success logit lowered by 1 to 4: another model, more doubtful of success, that the
    planner must keep its margin with."""
    shipped = ModelBundle.load(DEFAULT_BUNDLE_DIR)
    if seed == 0:
        return shipped
    rng = np.random.default_rng(seed)
    classifier = shipped["classifier"]
    success = classifier.outputs.index("success")
    shift = rng.uniform(-4.0, -1.0)   # success made rarer, so that the margin binds
    members = []
    for member in classifier.members:
        changed = {key: value * rng.uniform(0.9, 1.1, value.shape) if key[0] in "Wb" else value.copy()
                   for key, value in member.items()}
        changed["y_mean"][success] += shift
        members.append(changed)
    nets = dict(shipped.nets, classifier=dataclasses.replace(classifier, members=tuple(members)))
    return dataclasses.replace(shipped, nets=nets)


def assert_program_is_safe(plan: Plan, folder, name="carve.mod", cell: RobotCell = CELL):
    """Write ``plan`` as RAPID, or see it refused; what is written must keep every invariant above."""
    try:
        program = write_rapid(plan, folder / name, robot=cell.robot, workobject=cell.workobject)
    except PlannerError:
        assert not (folder / name).exists()
        return None
    tool, frame = GougeTool(), cell.workobject.pose()
    limits = np.degrees(cell.robot.joint_limits_rad)
    for cut in program.cuts:
        # the via targets that join it to the cut before, then its approach, frames and retract
        q_rad = np.array([via.q_rad for via in cut.entry] + list(cut.q_rad))
        trans = [via.trans_mm for via in cut.entry] + list(cut.trans_mm)
        rot = [via.rot_wxyz for via in cut.entry] + list(cut.rot_wxyz)
        q_deg = np.degrees(q_rad)
        assert (q_deg >= limits[:, 0] + JOINT_MARGIN_DEG - 1e-9).all() and \
            (q_deg <= limits[:, 1] - JOINT_MARGIN_DEG + 1e-9).all(), (cut.cut_id, q_deg.round(2).tolist())
        for q, trans_mm, rot_wxyz in zip(q_rad, trans, rot):
            reached = frame.actInv(cell.robot.flange_pose(q) * tool.flange_to_tcp())
            w, x, y, z = rot_wxyz
            expected = _rotation(w, x, y, z)
            assert np.allclose(reached.translation, trans_mm / 1000.0, atol=POSE_TOLERANCE), cut.cut_id
            assert np.allclose(reached.rotation, expected, atol=POSE_TOLERANCE), cut.cut_id
    text = (folder / name).read_text()
    _assert_speeds_keep_the_plan(plan, text)
    report = check_rapid(folder / name, robot=cell.robot, plan=plan)
    assert report.is_success(), report.summary()
    return text


def _rotation(w, x, y, z) -> np.ndarray:
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _assert_speeds_keep_the_plan(plan: Plan, text: str):
    """From the module's text alone: every speeddata under the tool-speed limit, every MoveL to cut K's
    frame F (or its retract, after its last frame) no faster than that frame's planned feed."""
    speeds = {name: float(value) for name, value in SPEEDDATA.findall(text)}
    assert speeds and max(speeds.values()) <= ISO_REDUCED_SPEED_MM_S
    moves = MOVE_L.findall(text)
    assert len(moves) == plan.n_frames + len(plan.cuts)
    for _, cut_number, frame, speed in moves:
        frames = plan.cuts[int(cut_number) - 1].frames
        feed = frames[-1 if frame == "ret" else int(frame)]["feed_mm_s"]
        assert speeds[speed] <= feed + SPEED_TOLERANCE_MM_S, (cut_number, frame, speeds[speed], feed)


def assert_margin_holds(plan: Plan, bundle: ModelBundle, margin: float, damage_margin: float):
    """Every frame of every cut: each classifier member's success logit >= margin (0 for a relaxed
    stroke) and damage logit <= -damage_margin (relaxed or not), recomputed from the frame's commands;
    the plan's p_success is the sigmoid of the members' mean logit."""
    classifier = bundle["classifier"]
    relaxed = {note["stroke"] for note in plan.notes if "classifier margin to 0" in note["reason"]}
    success, damage = classifier.outputs.index("success"), classifier.outputs.index("tool_damaging")
    inputs = {"target_depth_mm": "depth_mm"}
    for cut in plan.cuts:
        X = np.array([[frame[inputs.get(name, name)] for name in classifier.inputs] for frame in cut.frames])
        logits = classifier.predict_members(X)
        floor = (0.0 if cut.id in relaxed else margin) - LOGIT_TOLERANCE
        assert logits[:, :, success].min() >= floor, (cut.id, logits[:, :, success].min())
        assert logits[:, :, damage].max() <= LOGIT_TOLERANCE - damage_margin, (cut.id, logits[:, :, damage].max())
        p_success = 1.0 / (1.0 + np.exp(-logits[:, :, success].mean(axis=0)))
        np.testing.assert_allclose([f["predicted"]["p_success"] for f in cut.frames], p_success, atol=1e-6)


# ---- invariants over seeded random targets, bundles and plans -----------------------------------

@pytest.mark.parametrize("seed", range(4))
def test_boolean_plans_of_random_targets_reach_the_robot_safely(seed, tmp_path):
    plan = plan_panel(random_target(seed), "boolean", None, PanelSettings(workers=1, progress=False, robot=CELL)).plan
    assert plan.cuts
    assert assert_program_is_safe(plan, tmp_path) is not None


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_learned_plans_of_random_targets_and_bundles_keep_the_margin_and_the_robot_safe(seed, tmp_path):
    bundle = random_bundle(seed)
    plan = plan_panel(random_target(seed + 10), "learned", bundle,
                      PanelSettings(workers=1, progress=False, robot=CELL)).plan
    assert plan.cuts
    assert_margin_holds(plan, bundle, ClassifierMargin().margin, ClassifierMargin().damage_margin)
    assert_program_is_safe(plan, tmp_path)


ANGLES = st.floats(15, 75) | st.floats(0, 90)


@st.composite
def random_plans(draw):
    """Plans no planner made: frames mostly over the board, else anywhere from behind it to beyond the
    arm's reach, at any heading, tool angle, depth and feed (some over the tool-speed limit)."""
    cuts = []
    for c in range(draw(st.integers(1, 3))):
        on_board = draw(st.sampled_from([True, True, False]))
        x0 = draw(st.floats(20, 280) if on_board else st.floats(-300, 2500))
        y0 = draw(st.floats(20, 180) if on_board else st.floats(-300, 1500))
        heading = draw(st.floats(0, 359))
        step = np.array([np.cos(np.radians(heading)), np.sin(np.radians(heading))]) * 5.0
        frames = tuple({"x_mm": x0 + f * step[0], "y_mm": y0 + f * step[1], "heading_deg": heading,
                        "s_mm": 5.0 * f, "grain_angle_deg": 0.0, "tool_angle_deg": draw(ANGLES),
                        "depth_mm": draw(st.floats(0, 30)), "feed_mm_s": draw(st.floats(0.5, 200)),
                        "target_length_mm": 20.0} for f in range(draw(st.integers(1, 4))))
        cuts.append(Cut(f"p0-c{c:04d}", 0, frames))
    wrong_feed = draw(st.sampled_from([None, None, 0.04, 250.04, 400.0]))   # too slow to write, or too fast
    if wrong_feed is not None:
        cuts[0].frames[-1]["feed_mm_s"] = wrong_feed
    return Plan(board={}, tool={}, cuts=tuple(cuts))


PLACED = st.builds(lambda x, y, yaw: RobotCell(ROBOT, workobject=WorkObject((x, y, 50.0), yaw)),
                   st.floats(500, 1100), st.floats(-400, 400), st.floats(0, 359))


@settings(max_examples=15, derandomize=True, deadline=None, database=None)
@given(plan=random_plans(), cell=st.one_of(st.just(CELL), PLACED))
def test_any_plan_is_written_safely_or_refused_whole(tmp_path_factory, plan, cell):
    assert_program_is_safe(plan, tmp_path_factory.mktemp("rapid"), cell=cell)


# ---- names from user input never become code -----------------------------------------------------

INJECTIONS = ['c1"; MoveJ Evil, v1000, fine, tool0;', "c1\nENDPROC\nPROC main()\n  Stop;", "c1 ! \n MoveJ Evil",
              "ENDMODULE", "\\WObj:=wEvil", "c1\r\nWaitTime 99;"]


def _frames(y: float, feed: float) -> tuple:
    return tuple({"x_mm": x, "y_mm": y, "heading_deg": 0.0, "s_mm": x - 50.0, "grain_angle_deg": 0.0,
                  "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": feed, "target_length_mm": 20.0}
                 for x in (50.0, 60.0, 70.0))


@pytest.mark.parametrize("code", INJECTIONS)
def test_names_from_user_input_never_become_code(code, tmp_path):
    board = {"length_mm": 300, "width_mm": 200, "thickness_mm": 40, "grain_direction_deg": 0, "species": code}
    plan = Plan(board=board, tool={"name": code, "width_mm": 20, "radius_mm": 10}, planner=code,
                cuts=(Cut(code, 0, _frames(100.0, 15.0)), Cut(code + "2", 0, _frames(120.0, 12.5))),
                notes=({"stroke": code, "action": code, "reason": code},))
    # a file name that is no module name is refused, not made into one (carve rapid and write_rapid alike)
    with pytest.raises(PlannerError, match=r"cannot name the module, which is named after the file"):
        write_rapid(plan, tmp_path / "evil\"; Stop;.mod")
    assert not (tmp_path / "evil\"; Stop;.mod").exists()
    text = assert_program_is_safe(plan, tmp_path, name="evil.mod")
    assert text is not None and "\r" not in text
    code = "\n".join(line.split("!")[0] for line in text.splitlines())   # comments hold the ids, sanitised
    for piece in ('"; MoveJ', "MoveJ Evil", "Stop;", "WaitTime 99", ":=wEvil", "PROC main()\n  Stop"):
        assert piece not in code
    module = parse_module(text, "evil.mod")
    assert re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", module.name)
    names = [d.name for d in module.declarations] + [r.name for r in module.routines]
    statements = [s.name for r in module.routines for s in r.statements]
    assert all(WRITTEN_NAME.fullmatch(name) for name in names + statements if name not in
               ("MoveJ", "MoveL", "ConfJ", "ConfL")), names + statements
    ids = re.findall(r"! Cut \d+ of \d+: plan cut (.*), pass \d+, \d+ frames\.$", text, re.MULTILINE)
    assert len(ids) == 2 and all(re.fullmatch(r"[A-Za-z0-9_.\-]+", cut_id) for cut_id in ids), ids


# ---- carve check-rapid catches each planted fault ------------------------------------------------

@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """(folder, module text) of a two-cut plan written as RAPID, and the plan beside it."""
    folder = tmp_path_factory.mktemp("planted")
    board = {"length_mm": 300, "width_mm": 200, "thickness_mm": 40, "grain_direction_deg": 0, "species": "lime"}
    plan = Plan(board=board, tool={"name": "gouge-9-20", "width_mm": 20, "radius_mm": 10},
                cuts=(Cut("p0-c0001", 0, _frames(100.0, 15.0)), Cut("p0-c0002", 0, _frames(120.0, 12.5))))
    plan.save(folder / "plan.json")
    write_rapid(plan, folder / "carve.mod")
    return folder, (folder / "carve.mod").read_text()


TARGET_1 = "c0001_001 := [[60, 100, -1], [0, 0.8660254, 0, 0.5], [-1, 0, 0, 0]"
PLANTED = [
    ("a target moved off its plan frame", TARGET_1, TARGET_1.replace("[60, 100, -1]", "[60, 2500, -1]"),
     "lies 2400 mm from frame 1 of plan cut 'p0-c0001'"),
    ("joint 1 beyond its range", TARGET_1, TARGET_1.replace("[-1, 0, 0, 0]", "[3, 0, 0, 0]"),
     "robconf quadrant 3 puts joint_1 at 338.7 deg; it must be in [-180.0, 180.0] deg"),
    ("joint 4 beyond its range", TARGET_1, TARGET_1.replace("[-1, 0, 0, 0]", "[-1, 4, 0, 0]"),
     "puts joint_4 at 423.4 deg; it must be in [-200.0, 200.0] deg"),
    ("a speed over the tool-speed limit", "vFeed15_0 := [15,", "vFeed15_0 := [300,",
     "v_tcp is 300 mm/s; it must be in [0.1, 250] mm/s, from the slowest feed a plan holds to the tool-speed limit"),
    ("a speed over the planned feed", "vFeed15_0 := [15,", "vFeed15_0 := [40,",
     "vFeed15_0 is 40 mm/s, faster than the 15 mm/s planned for frame 0 of plan cut 'p0-c0001'"),
    ("an injected instruction", "    MoveL c0001_001,", "    SetDO doSpindle, 1;\n    MoveL c0001_001,",
     "SetDO is neither a routine of the program nor an instruction this checker reads"),
    ("an injected statement", "MoveL c0001_001, vFeed15_0",
     "MoveL c0001_001, vFeed15_0; MoveJ home, v1000, fine, tool0; MoveL c0001_001, vFeed15_0", "rapidchecker"),
    ("code in a string", '[FALSE, TRUE, "",', '[FALSE, TRUE, ""; Stop; "",', ".mod line 7: syntax: expected ',' or ']' after the string"),
    ("a reserved word as a name", "c0001_002", "ENDFOR", "syntax: 'ENDFOR' is a RAPID reserved word; it cannot name the robtarget"),
    ("an over-long identifier", "vFeed15_0", "vFeed15_0_and_a_name_that_is_far_too_long",
     "'vFeed15_0_and_a_name_that_is_far_too_long' is 41 characters long; RAPID allows at most 32"),
]


def _check_rapid_cli(*arguments) -> tuple:
    stderr, stdout = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(stdout):
        status = main(["check-rapid", *map(str, arguments)])
    return status, stderr.getvalue() + stdout.getvalue()


def test_the_unchanged_module_passes_against_its_plan(written):
    folder, _ = written
    status, output = _check_rapid_cli(folder / "carve.mod", "--plan", folder / "plan.json")
    assert status == 0 and "no cut is faster than its planned feed" in output, output


@pytest.mark.parametrize("fault, old, new, reason", PLANTED, ids=[fault for fault, *_ in PLANTED])
def test_check_rapid_catches_a_planted_fault(written, fault, old, new, reason):
    folder, text = written
    assert old in text
    planted = folder / "carve.mod".replace("carve", re.sub(r"\W", "_", fault))
    planted.write_text(text.replace(old, new, 1))
    status, output = _check_rapid_cli(planted, "--plan", folder / "plan.json")
    assert status != 0 and output.count("\n") == 1 and reason in output, output


def test_check_rapid_catches_a_target_out_of_reach_without_the_plan(written):
    folder, text = written
    planted = folder / "out_of_reach.mod"
    # the retract, in the air: a frame moved 2.4 m sideways is refused first for running across its heading
    planted.write_text(text.replace("c0001_ret := [[70, 100, 20]", "c0001_ret := [[70, 2500, 20]", 1))
    status, output = _check_rapid_cli(planted)
    assert status != 0 and output.count("\n") == 1 and "out of reach: the wrist centre would be" in output, output


def test_cuts_joined_through_via_targets_keep_every_invariant(tmp_path):
    """Cuts at opposite corners, in opposite directions: one MoveJ would swing too low, so the writer
    lifts, crosses and lowers through via targets, moves at air speed that are no frame of the plan."""
    def frames(x0, y0, heading, feed):
        step = 10.0 * np.array([np.cos(np.radians(heading)), np.sin(np.radians(heading))])
        return tuple({"x_mm": x0 + k * step[0], "y_mm": y0 + k * step[1], "heading_deg": heading, "s_mm": 10.0 * k,
                      "grain_angle_deg": 0.0, "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": feed,
                      "target_length_mm": 20.0} for k in range(3))

    plan = Plan(board={}, tool={}, cuts=(Cut("a", 0, frames(20.0, 20.0, 0.0, 15.0)),
                                         Cut("b", 0, frames(280.0, 180.0, 180.0, 12.0))))
    text = assert_program_is_safe(plan, tmp_path)
    assert "MoveL c0002_lift, vAir" in text and "MoveL c0002_app, vAir" in text


def test_a_speed_over_the_planned_feed_passes_without_the_plan(written):
    """What --plan adds: 40 mm/s is under the tool-speed limit, so only the plan shows it too fast."""
    folder, text = written
    planted = folder / "faster.mod"
    planted.write_text(text.replace("vFeed15_0 := [15,", "vFeed15_0 := [40,"))
    assert _check_rapid_cli(planted)[0] == 0
    assert _check_rapid_cli(planted, "--plan", folder / "plan.json")[0] != 0
