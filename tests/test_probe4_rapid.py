"""check_rapid's rules for what the fourth outside probe slipped past it.

Each module is one ``carve rapid`` writes for a small two-cut plan, then edited as the probe edited
it: routines that call each other billions of times without moving, a cut's approach deleted (the
gouge then runs from the last retract diagonally into the next cut's first frame), two frames of a cut
swapped (the gouge runs back, heel first), Unicode format characters (bidirectional marks) in a
comment, and a tooldata whose load is not one the arm carries or not a load at all. Each test asserts
the one-line message and its check; the unedited module passes, with and without its plan.
"""

import re
import time

import pytest

from planner.errors import PlannerError
from planner.plan import Cut, Plan
from planner.plan_checks import MAX_HEADING_OFF_TRAVEL_DEG
from planner.rapid import calls
from planner.rapid.calls import MAX_RUN_CALLS, run_moves
from planner.rapid.payload import PAYLOAD_KG
from planner.rapid.reach import Move
from planner.rapid.writer import rapid_program
from robot_model import GougeTool
from robot_model.irb1600 import VARIANTS
from rapid_edits import line_of, replaced_once, report_on

BOARD = {"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0, "grain_direction_deg": 0.0, "species": "lime"}
TOOL = {"name": "gouge-9-20", "width_mm": 20.0, "radius_mm": 10.0}


def frames(y_mm: float, depth_mm: float) -> tuple:
    return tuple({"x_mm": x, "y_mm": y_mm, "heading_deg": 0.0, "s_mm": x - 50.0, "grain_angle_deg": 0.0,
                  "tool_angle_deg": 30.0, "depth_mm": depth_mm, "feed_mm_s": 15.0, "target_length_mm": 20.0}
                 for x in (50.0, 60.0, 70.0))


PLAN = Plan(board=BOARD, tool=TOOL, cuts=(Cut("c1", 0, frames(100.0, 1.0)), Cut("c2", 0, frames(130.0, 1.5))))
MODULE = rapid_program(PLAN, "probe").modules[0]
TOOLDATA = "PERS tooldata tGouge := [TRUE, [[0, 0, 210], [1, 0, 0, 0]], [1.2, [0, 0, 70], [1, 0, 0, 0], 0, 0, 0]];"


def edited(old: str, new: str, text: str = MODULE) -> str:
    return replaced_once(old, new, text)


def move_line(target: str, text: str = MODULE) -> str:
    """The whole line (with its newline) of the move to ``target``."""
    return re.search(rf"^ *Move[LJ] {target},[^\n]*\n", text, re.M).group(0)


def issues(report) -> list:
    return [(issue.check, issue.message) for issue in report.issues]


@pytest.mark.parametrize("plan", [None, PLAN], ids=["alone", "with its plan"])
def test_the_written_module_passes(plan, tmp_path):
    report = report_on(MODULE, tmp_path, plan)
    assert report.is_success(), report.summary()
    assert TOOLDATA in MODULE and move_line("c0002_app").lstrip().startswith("MoveJ")   # what the edits below assume


# ---- calls that move nothing -----------------------------------------------------------------------

def fan_module(n_routines: int, fan_out: int) -> str:
    """MODULE with PROC Fan0 .. Fan{n-1}, each calling the next ``fan_out`` times, main calling Fan0 first."""
    procs = "".join(f"  PROC Fan{k}()\n" + f"    Fan{k + 1};\n" * fan_out * (k + 1 < n_routines) + "  ENDPROC\n\n"
                    for k in range(n_routines))
    text = edited("  PROC main()\n    ConfJ \\On;\n", "  PROC main()\n    Fan0;\n    ConfJ \\On;\n")
    return edited("\n  PROC Cut0001()", "\n" + procs + "  PROC Cut0001()", text)


def routines_of(steps: dict) -> dict:
    """Stand-ins for the routines of ``steps``: ``run_moves`` reads only their names."""
    return {key: type("Routine", (), {"name": key.title()}) for key in steps}


def test_calls_that_move_nothing_are_bounded_and_refused_without_following_them(tmp_path):
    report = report_on(fan_module(12, 10), tmp_path)   # 10^11 calls
    assert issues(report) == [("structure", f"PROC main calls Fan0, call 1 from main, and Fan0 makes more than "
                                            f"{MAX_RUN_CALLS} calls in turn; the checker follows at most "
                                            f"{MAX_RUN_CALLS} calls from main, and checks no move")]
    steps = {f"fan{k}": [f"fan{k + 1}"] * 10 for k in range(40)} | {"fan40": [], "main": ["fan0"]}   # 10^40
    started = time.perf_counter()
    moves, problems = run_moves(routines_of(steps), steps, None)
    assert time.perf_counter() - started < 0.5 and moves == [] and len(problems) == 1


def test_calls_up_to_the_bound_are_followed_and_one_more_is_refused_naming_it(monkeypatch):
    monkeypatch.setattr(calls, "MAX_RUN_CALLS", 30)
    refused = ("structure", "PROC Main calls Fan, call 23 from main, and Fan makes 10 calls in turn; the checker "
                            "follows at most 30 calls from main, and checks no move")
    for n_leaves, expected in ((9, []), (10, [refused])):
        steps = {"main": ["fan"] * 3, "fan": ["leaf"] * n_leaves, "leaf": []}   # 3 + 3 * n_leaves calls
        assert run_moves(routines_of(steps), steps, None) == ([], expected)


def test_moves_past_their_bound_are_refused_and_none_checked(monkeypatch):
    monkeypatch.setattr(calls, "MAX_RUN_MOVES", 5)
    move = Move("MoveL", None, None, None, "probe.mod line 9")
    for n_moves, expected in ((5, ([move] * 5, [])), (6, ([], [("structure", "main runs more than 5 moves through its "
                                                                            "calls; the checker follows at most that "
                                                                            "many, and checks none")]))):
        steps = {"main": ["cut"] * n_moves, "cut": [move]}
        assert run_moves(routines_of(steps), steps, None) == expected


def test_a_recursion_is_named_once_however_often_it_is_called():
    steps = {"main": ["fan"] * 50, "fan": ["loop"] * 50, "loop": ["loop"]}
    named = ("structure", "PROC Loop calls Loop, which is already running: the program would never end")
    assert run_moves(routines_of(steps), steps, None) == ([], [named])


# ---- entering the wood -----------------------------------------------------------------------------

@pytest.mark.parametrize("plan", [None, PLAN], ids=["alone", "with its plan"])
def test_a_deleted_approach_leaves_a_move_into_the_wood_from_the_side_which_is_refused(plan, tmp_path):
    text = edited(move_line("c0002_app"), "")
    report = report_on(text, tmp_path, plan)
    line = line_of(text, "MoveL c0002_000")
    assert issues(report) == [("entry", f"robtarget c0002_000 (MoveL, probe.mod line {line}): goes into the wood "
                                        "(z = -1.5 mm) from c0001_ret (z = 20 mm) 36.06 mm to the side, turning the "
                                        "tool 0 deg; a move into the wood must come straight down, at most 0.01 mm off "
                                        "the vertical and 0.01 deg turned, as from carve rapid's approach")]


@pytest.mark.parametrize("old, new, side, turn", [
    ("c0002_app := [[50, 130, 20]", "c0002_app := [[50.02, 130, 20]", "0.02", "0"),
    ("c0002_app := [[50, 130, 20], [0, 0.8660254, 0, 0.5]", "c0002_app := [[50, 130, 20], [0, 0.8660254, 0.0005, 0.5]",
     "0", "0.0573")])   # 2 asin(0.0005) deg
def test_an_approach_off_the_vertical_or_turned_is_refused(old, new, side, turn, tmp_path):
    text = edited(old, new)
    report = report_on(text, tmp_path)
    line = line_of(text, "MoveL c0002_000")
    assert issues(report) == [("entry", f"robtarget c0002_000 (MoveL, probe.mod line {line}): goes into the wood "
                                        f"(z = -1.5 mm) from c0002_app (z = 20 mm) {side} mm to the side, turning the "
                                        f"tool {turn} deg; a move into the wood must come straight down, at most 0.01 "
                                        "mm off the vertical and 0.01 deg turned, as from carve rapid's approach")]


def test_an_approach_within_the_writers_rounding_passes(tmp_path):
    report = report_on(edited("c0002_app := [[50, 130, 20]", "c0002_app := [[50.005, 130, 20]"), tmp_path)
    assert report.is_success(), report.summary()


def test_a_cut_ramping_in_from_a_frame_on_the_boards_top_passes(tmp_path):
    ramp = tuple(dict(frame, depth_mm=depth) for frame, depth in zip(frames(100.0, 1.0), (0.0, 0.5, 1.0)))
    plan = Plan(board=BOARD, tool=TOOL, cuts=(Cut("c1", 0, ramp),))
    text = rapid_program(plan, "probe").modules[0]
    assert "c0001_000 := [[50, 100, 0]" in text
    for given in (None, plan):
        report = report_on(text, tmp_path, given)
        assert report.is_success(), report.summary()


def test_a_first_move_into_the_wood_is_refused(tmp_path):
    text = edited(move_line("c0001_app"), "")
    report = report_on(text, tmp_path)
    line = line_of(text, "MoveL c0001_000")
    assert ("entry", f"robtarget c0001_000 (MoveL, probe.mod line {line}): the program's first move goes into the "
                     "wood (z = -1 mm) from wherever the robot stands; carve rapid's first move is to the approach "
                     "above the first cut") in issues(report)


# ---- travel through the wood -----------------------------------------------------------------------

def test_two_frames_swapped_run_the_gouge_heel_first_which_is_refused(tmp_path):
    first, second = move_line("c0001_001"), move_line("c0001_002")
    text = edited(first + second, second + first)
    report = report_on(text, tmp_path)
    line = line_of(text, "MoveL c0001_001")
    assert issues(report) == [("travel", f"robtarget c0001_001 (MoveL, probe.mod line {line}): runs from c0001_002 "
                                         "through the wood at 180.0 deg, 180.0 deg off the tool's heading at c0001_002 "
                                         f"(0.0 deg); a move in the wood must run within "
                                         f"{MAX_HEADING_OFF_TRAVEL_DEG:g} deg of the heading at both its ends (45.01 "
                                         "with the written rounding), the gouge driven edge first, not heel first")]


def test_a_move_across_the_heading_is_refused_and_one_within_45_deg_passes(tmp_path):
    across = report_on(edited("c0001_001 := [[60, 100, -1]", "c0001_001 := [[51, 110, -1]"), tmp_path)
    assert [check for check, _ in issues(across)] == ["travel"]
    assert "runs from c0001_000 through the wood at 84.3 deg, 84.3 deg off" in across.issues[0].message
    within = report_on(edited("c0001_001 := [[60, 100, -1]", "c0001_001 := [[60, 109, -1]"), tmp_path)
    assert within.is_success(), within.summary()


def test_a_vertical_tool_has_no_heading_to_hold_a_move_to(tmp_path):
    upright = tuple(dict(frame, tool_angle_deg=90.0) for frame in frames(100.0, 1.0))
    text = rapid_program(Plan(board=BOARD, tool=TOOL, cuts=(Cut("c1", 0, upright),)), "probe").modules[0]
    first, second = move_line("c0001_001", text), move_line("c0001_002", text)
    report = report_on(edited(first + second, second + first, text), tmp_path)
    assert report.is_success(), report.summary()


# ---- format characters -----------------------------------------------------------------------------

@pytest.mark.parametrize("character", ["\u061c", "\u200e", "\u200f", "\u200b", "\u00ad", "\u2066", "\ufeff",
                                       "\U000e0041"])
def test_a_format_character_in_a_comment_is_refused_naming_it_line_and_column(character, tmp_path):
    comment = MODULE.split("\n")[2]
    assert comment.startswith("  ! ")
    report = report_on(edited(comment, comment[:6] + character + comment[6:]), tmp_path)
    assert issues(report)[0] == ("syntax", f"probe.mod line 3: syntax: control character U+{ord(character):04X} in "
                                           "the module; a module holds printable text, tabs and line breaks only "
                                           "(column 7)")


def test_a_byte_order_mark_at_the_start_is_refused_too(tmp_path):
    report = report_on("\ufeff" + MODULE, tmp_path)
    assert issues(report)[0] == ("syntax", "probe.mod line 1: syntax: control character U+FEFF in the module; a "
                                           "module holds printable text, tabs and line breaks only (column 1)")


def test_printable_text_beyond_ascii_in_a_comment_still_passes(tmp_path):
    comment = MODULE.split("\n")[2]
    report = report_on(edited(comment, comment + " Lindenholz, \u00e9b\u00e8ne, \u6728"), tmp_path)
    assert report.is_success(), report.summary()


# ---- the tool's load -------------------------------------------------------------------------------

@pytest.mark.parametrize("load, message", [
    ("[1.2, [0, 0, 70], [5, 0, 0, 0], 0, 0, 0]",
     "tooldata tGouge (probe.mod line 6) load's axes of moment (aom) [5, 0, 0, 0] has norm 5; it must be 1 within "
     "1e-05 (a normalised quaternion)"),
    ("[1.2, [0, 0, 70], [1, 0, 0, 0], 0, -5, 0]",
     "tooldata tGouge (probe.mod line 6): the load's moment of inertia iy is -5 kg m^2; it must be >= 0 kg m^2 (a mass "
     "has no negative moment of inertia)"),
    ("[500, [0, 0, 70], [1, 0, 0, 0], 0, 0, 0]",
     "tooldata tGouge (probe.mod line 6): the load's mass is 500 kg, over the 10 kg rated payload of an "
     "irb1600-10-1.45 (ABB's product specification)"),
    ("[1.2, [0, 0, 1000000], [1, 0, 0, 0], 0, 0, 0]",
     "tooldata tGouge (probe.mod line 6): the load's centre of gravity [0, 0, 1e+06] mm is 1e+06 mm from the flange; "
     "it must be within 1000 mm (a plausibility bound: ABB's load diagram allows less the farther out it lies)"),
])
def test_a_tool_load_the_arm_cannot_carry_or_no_load_at_all_is_refused_once(load, message, tmp_path):
    text = edited(TOOLDATA, TOOLDATA.replace("[1.2, [0, 0, 70], [1, 0, 0, 0], 0, 0, 0]", load))
    assert line_of(text, "tooldata tGouge") == 6
    assert issues(report_on(text, tmp_path)) == [("data", message)]   # once, not once per move


def test_a_tool_at_its_rated_payload_passes_and_the_writer_refuses_a_heavier_one(tmp_path):
    text = edited(TOOLDATA, TOOLDATA.replace("[1.2, [0, 0, 70]", "[10, [0, 0, 70]"))
    assert report_on(text, tmp_path).is_success()
    # A tool over the IRB 1600-10's 10 kg is refused as it is made (robot_model.tool.MAX_MASS_KG, probe 10);
    # the writer holds the 6 kg variant to its own payload.
    with pytest.raises(PlannerError, match=r"^tool: the load's mass is 7 kg, over the 6 kg rated payload of an "
                                           r"irb1600-6-1\.2 \(ABB's product specification\)$"):
        rapid_program(PLAN, "probe", robot="irb1600-6-1.2", tool=GougeTool(mass_kg=7.0))


def test_every_robot_variant_has_its_rated_payload():
    assert set(PAYLOAD_KG) == set(VARIANTS)
