"""check_rapid's rules on data the probe slipped past it, and the order and length of its syntax messages.

Each module is one ``carve rapid`` writes for a small plan, then edited as the outside probe edited
it: a zonedata of negative size, a work object held by the robot or moved by a mechanical unit, a
tool pointing back into the wrist, control characters, misspelled numbers, code in a string, a
missing ENDMODULE and a reserved word as a name; and, from a later probe, a quaternion not of norm 1, a
tool turned round mid-cut, configuration monitoring off, frames left out or swapped, two board lines,
a work object other than the plan's and a move without its work object. The oracle for zones is ABB's own table of
predefined zonedata (*RAPID Instructions, Functions and Data types*, zonedata), which every rule
must let through.
"""

import re

import pytest

from planner.plan import Cut, Plan
from planner.rapid.grammar import MAX_RAPIDCHECKER_MESSAGE
from planner.rapid.writer import rapid_program
from rapid_edits import line_of, replaced_once, report_on

BOARD = {"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0, "grain_direction_deg": 0.0, "species": "lime"}
TOOL = {"name": "gouge-9-20", "width_mm": 20.0, "radius_mm": 10.0}
FRAMES = tuple({"x_mm": x, "y_mm": 100.0, "heading_deg": 0.0, "s_mm": x - 50.0, "grain_angle_deg": 0.0,
                "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": 15.0, "target_length_mm": 20.0}
               for x in (50.0, 60.0, 70.0))
PLAN = Plan(board=BOARD, tool=TOOL, cuts=(Cut("c1", 0, FRAMES),))
MODULE = rapid_program(PLAN, "probe").modules[0]
ORIENTATION = "c0001_001 := [[60, 100, -1], [0, 0.8660254, 0, 0.5]"
FIRST_CUT_MOVE = "MoveL c0001_001, "
PREDEFINED_ZONES = {   # ABB's values: [finep, pzone_tcp, pzone_ori, pzone_eax, zone_ori, zone_leax, zone_reax]
    "fine": "[TRUE, 0, 0, 0, 0, 0, 0]", "z0": "[FALSE, 0.3, 0.3, 0.3, 0.03, 0.3, 0.03]",
    "z1": "[FALSE, 1, 1, 1, 0.1, 1, 0.1]", "z10": "[FALSE, 10, 15, 15, 1.5, 15, 1.5]",
    "z200": "[FALSE, 200, 300, 300, 30, 300, 30]"}


def edited(old: str, new: str, text: str = MODULE) -> str:
    return replaced_once(old, new, text)


def with_zone(values: str) -> str:
    """MODULE with ``zTest := values`` declared before the first speeddata and used by one cutting move."""
    declared = edited("  CONST speeddata vAir", f"  CONST zonedata zTest := {values};\n  CONST speeddata vAir")
    move = re.search(re.escape(FIRST_CUT_MOVE) + r"(\w+), (\w+),", declared)
    return declared.replace(move.group(0), f"{FIRST_CUT_MOVE}{move.group(1)}, zTest,", 1)


def test_the_written_module_passes(tmp_path):
    report = report_on(MODULE, tmp_path)
    assert report.is_success(), report.summary()


def test_the_written_module_passes_against_its_plan_and_the_cell_it_names(tmp_path):
    cell = {"variant": "irb1600-10-1.45", "workobject": {"origin_mm": [940.0, -150.0, 50.0], "yaw_deg": 90.0}}
    for plan in (PLAN, Plan(board=BOARD, tool=TOOL, cuts=PLAN.cuts, robot=cell)):
        report = report_on(MODULE, tmp_path, plan)
        assert report.is_success() and report.against_plan, report.summary()


# ---- zonedata --------------------------------------------------------------------------------------

@pytest.mark.parametrize("zone", sorted(PREDEFINED_ZONES))
def test_every_predefined_zone_declared_by_hand_passes(zone, tmp_path):
    report = report_on(with_zone(PREDEFINED_ZONES[zone]), tmp_path)
    assert report.is_success(), report.summary()


@pytest.mark.parametrize("values, message", [
    ("[FALSE, -5, 0, 0, 0, 0, 0]", "pzone_tcp is -5 mm; every zone size must be >= 0"),
    ("[FALSE, 1, 1, 1, -0.1, 1, 0.1]", "zone_ori is -0.1 deg; every zone size must be >= 0"),
    ("[FALSE, 10, 5, 15, 1.5, 15, 1.5]", "pzone_ori is 5 mm, less than pzone_tcp's 10 mm; it must be at least "
                                         "pzone_tcp (the controller would raise it unasked)"),
    ("[FALSE, 10, 15, 2, 1.5, 15, 1.5]", "pzone_eax is 2 mm, less than pzone_tcp's 10 mm"),
])
def test_a_zone_of_negative_size_or_out_of_abbs_order_is_refused(values, message, tmp_path):
    text = with_zone(values)
    report = report_on(text, tmp_path)
    at = f"zonedata zTest (probe.mod line {line_of(text, 'zonedata zTest')}): "
    assert [(i.check, i.message[:len(at)]) for i in report.issues] == [("data", at)], report.issues
    assert message in report.issues[0].message


# ---- the work object and the tool ------------------------------------------------------------------

@pytest.mark.parametrize("old, new, message", [
    ("wobjdata wBoard := [FALSE, TRUE", "wobjdata wBoard := [TRUE, TRUE",
     "robhold is TRUE, a work object held by the robot: every target would move with the tool"),
    ('wobjdata wBoard := [FALSE, TRUE, ""', 'wobjdata wBoard := [FALSE, TRUE, "STN1"',
     "ufprog is TRUE and ufmec 'STN1': a user frame moved by a mechanical unit, which the checker does not model"),
    ('wobjdata wBoard := [FALSE, TRUE, ""', 'wobjdata wBoard := [FALSE, FALSE, ""', "ufprog is FALSE"),
])
def test_a_work_object_the_checker_cannot_place_is_refused_once(old, new, message, tmp_path):
    text = edited(old, new)
    report = report_on(text, tmp_path)
    at = f"wobjdata wBoard (probe.mod line {line_of(text, 'wobjdata wBoard')}): "
    assert [i.check for i in report.issues] == ["data"], report.issues   # and no move solved in it
    assert report.issues[0].message.startswith(at + message.split(":")[0]) and message in report.issues[0].message


def test_a_tool_pointing_back_into_the_wrist_is_refused_naming_it(tmp_path):
    tcp = re.search(r"tooldata tGouge := \[TRUE, \[\[0, 0, (\d+)\]", MODULE)
    text = edited(tcp.group(0), tcp.group(0).replace(f"0, 0, {tcp.group(1)}]", f"0, 0, -{tcp.group(1)}]"))
    report = report_on(text, tmp_path)
    assert [i.check for i in report.issues] == ["data"], report.issues   # not a robconf message per move
    assert report.issues[0].message == (
        f"tooldata tGouge (probe.mod line {line_of(text, 'tooldata tGouge')}): its TCP is at z = -{tcp.group(1)} mm "
        "along the flange's z axis; it must be > 0 mm (a tool points away from the flange, not back into the wrist)")


# ---- control characters ----------------------------------------------------------------------------

@pytest.mark.parametrize("character", ["\0", "\x1b", "\x7f", "\x85", "\u202e"])
def test_a_control_character_in_a_comment_is_refused_naming_line_and_column(character, tmp_path):
    comment = MODULE.split("\n")[1]
    assert comment.startswith("  ! ")
    text = edited(comment, comment[:6] + character + comment[6:])
    report = report_on(text, tmp_path)
    first = report.issues[0]
    assert (first.check, first.message) == ("syntax", f"probe.mod line 2: syntax: control character "
                                                      f"U+{ord(character):04X} in the module; a module holds printable "
                                                      "text, tabs and line breaks only (column 7)")
    assert all(c.isprintable() for issue in report.issues for c in issue.message)


def test_tabs_and_crlf_line_ends_are_still_read(tmp_path):
    report = report_on(MODULE.replace("\n", "\r\n").replace("  ! ", "\t! ", 1), tmp_path)
    assert not [i for i in report.issues if "syntax: " in i.message], report.issues


# ---- the reader's message first, rapidchecker's short ----------------------------------------------

TARGET = "c0001_001 := [["


def a_target_at(position: str) -> str:
    start = MODULE.index(TARGET) + len(TARGET)
    return MODULE[:start] + position + MODULE[MODULE.index("]", start):]


@pytest.mark.parametrize("case, text, needle, message", [
    ("hex", a_target_at("0x1B, 100, -1"), TARGET, "'0x1B' is not a number this reader reads: carve writes ASCII "
                                                  "decimal digits, an optional point and an exponent"),
    ("underscore", a_target_at("2_7.5, 100, -1"), TARGET, "'2_7.5' is not a number this reader reads"),
    ("other digits", a_target_at("\uff16\uff10, 100, -1"), TARGET, "'\uff16\uff10' is not a number this reader reads"),
    ("code in a string", edited('[FALSE, TRUE, "",', '[FALSE, TRUE, "x"; Stop; "",'), "wobjdata wBoard",
     "expected ',' or ']' after the string \"x\", found ';': a string ends at its next lone '\"'"),
    ("reserved word", MODULE.replace("vAir", "ENDPROC"), "speeddata ENDPROC",
     "'ENDPROC' is a RAPID reserved word; it cannot name the speeddata"),
])
def test_a_bad_token_is_named_first_by_the_reader_with_its_column(case, text, needle, message, tmp_path):
    report = report_on(text, tmp_path)
    line = line_of(text, needle)
    first = report.issues[0]
    assert first.check == "syntax" and first.message.startswith(f"probe.mod line {line}: syntax: {message}"), first
    column = int(re.search(r"\(column (\d+)\)$", first.message).group(1))
    bad = re.search(r"'(.+?)'", message).group(1) if case != "code in a string" else ";"
    assert text.split("\n")[line - 1][column - 1:].startswith(bad), (column, text.split("\n")[line - 1])


def test_a_missing_endmodule_is_named_by_the_reader_first(tmp_path):
    text = MODULE.replace("ENDMODULE", "")
    report = report_on(text, tmp_path)
    assert report.issues[0].message == (f"probe.mod line {text.count(chr(10)) + 1}: syntax: MODULE probe has no "
                                        "ENDMODULE: the file ends inside it (column 1)")
    assert any("rapidchecker" in issue.message for issue in report.issues[1:])


def test_rapidchecker_messages_are_one_short_line(tmp_path):
    report = report_on(MODULE.replace("vAir", "ENDPROC"), tmp_path)
    theirs = [issue.message for issue in report.issues if ": rapidchecker: " in issue.message]
    assert theirs, report.issues
    for message in theirs:
        said = message.split(": rapidchecker: ", 1)[1]
        assert "\n" not in message and len(said) <= MAX_RAPIDCHECKER_MESSAGE, message
    assert any(message.endswith("...") for message in theirs)   # the grammar it spells out is cut


# ---- orientations, configuration monitoring, the plan's frames and cell ----------------------------

def line_with(text: str, needle: str) -> str:
    return f"probe.mod line {line_of(text, needle)}"


@pytest.mark.parametrize("quaternion, norm", [("0, 0, 0, 0", "0"), ("0, 0.5, 0, 0.5", "0.707107")])
def test_a_robtarget_quaternion_not_of_norm_one_is_refused(quaternion, norm, tmp_path):
    text = edited(ORIENTATION, ORIENTATION.replace("0, 0.8660254, 0, 0.5", quaternion))
    report = report_on(text, tmp_path)
    assert [(i.check, i.message) for i in report.issues] == [("data", (
        f"robtarget c0001_001 (probe.mod line {line_of(text, 'c0001_001 :=')}) orientation [{quaternion}] has norm "
        f"{norm}; it must be 1 within 1e-05 (a normalised quaternion)"))], report.issues


def test_a_tool_turned_round_between_two_frames_of_a_cut_is_refused(tmp_path):
    text = edited(ORIENTATION, ORIENTATION.replace("0, 0.8660254, 0, 0.5", "1, 0, 0, 0"))
    report = report_on(text, tmp_path)
    turns = [i.message for i in report.issues if i.check == "reorientation"]
    assert turns[0] == (f"robtarget c0001_001 (MoveL, {line_with(text, 'MoveL c0001_001')}): turns the tool 180 deg "
                        "from c0001_000, within one cut; a MoveL within a cut may turn it at most 135 deg"), turns
    assert len(turns) == 2   # and back again to c0001_002


@pytest.mark.parametrize("instruction", ["ConfJ", "ConfL"])
def test_configuration_monitoring_off_is_refused(instruction, tmp_path):
    text = edited(f"{instruction} \\On;", f"{instruction} \\Off;")
    report = report_on(text, tmp_path)
    assert [(i.check, i.message) for i in report.issues] == [("configuration", (
        f"{line_with(text, instruction + ' ')}: {instruction} \\Off turns configuration monitoring off, so the robot "
        "may reach a target in another robconf than the one checked; carve rapid writes \\On"))], report.issues


@pytest.mark.parametrize("old, new, moved, expected", [
    ("    MoveL c0001_001,", "    ! MoveL c0001_001,", 2, 1),   # a frame commented out
    ("    MoveL c0001_001, vFeed15_0, z1,", "    MoveL c0001_002, vFeed15_0, z1,", 2, 1),   # one twice, one never
])
def test_given_the_plan_a_frame_left_out_or_out_of_turn_is_refused(old, new, moved, expected, tmp_path):
    text = edited(old, new)
    assert report_on(text, tmp_path).is_success()   # without the plan nothing tells
    report = report_on(text, tmp_path, PLAN)
    line = text.split("\n").index(next(l for l in text.split("\n") if l.startswith(f"    MoveL c0001_{moved:03d},"))) + 1
    assert [(i.check, i.message) for i in report.issues] == [("plan", (
        f"robtarget c0001_{moved:03d} (MoveL, probe.mod line {line}): moves to frame {moved} of plan cut 'c1' where "
        f"frame {expected} is next; each of its 3 frames must be moved to once, in order"))], report.issues


def test_given_the_plan_two_frames_swapped_or_the_last_left_out_are_refused(tmp_path):
    swapped = edited("MoveL c0001_001, vFeed15_0, z1,", "MoveL c0001_00X, vFeed15_0, z1,").replace(
        "MoveL c0001_002, vFeed15_0, fine,", "MoveL c0001_001, vFeed15_0, fine,").replace("c0001_00X", "c0001_002")
    issues = report_on(swapped, tmp_path, PLAN).issues
    assert [i.message.split(": ", 1)[1] for i in issues if i.check == "plan"] == [
        "moves to frame 2 of plan cut 'c1' where frame 1 is next; each of its 3 frames must be moved to once, in order"]
    assert [i.check for i in issues if i.check != "plan"] == ["travel"]   # heel first; z1 where it turns back: 0.5 mm
    short = edited("    MoveL c0001_002,", "    ! MoveL c0001_002,")
    issues = report_on(short, tmp_path, PLAN).issues
    assert [i.message for i in issues if i.check == "plan"] == [
        "frame 2 of plan cut 'c1' (cut 1) is never moved to; each of its 3 frames must be moved to once, in order"]
    assert [i.check for i in issues if i.check != "plan"] == []


def test_two_board_lines_are_refused_as_ambiguous(tmp_path):
    board = MODULE.split("\n")[4]
    text = edited(board, board + "\n" + board.replace("40 mm thick", "400 mm thick"))
    report = report_on(text, tmp_path)
    assert [(i.check, i.message) for i in report.issues] == [("structure", (
        "probe.mod has 2 '! Board:' lines (lines 5, 6); carve rapid writes at most one, so which board the floor is "
        "held to is ambiguous"))], report.issues
    assert report.floor is None


def test_given_the_plan_a_work_object_away_from_the_plans_cell_is_refused(tmp_path):
    far = {"variant": "irb1600-10-1.45", "workobject": {"origin_mm": [5000.0, 0.0, 0.0], "yaw_deg": 90.0}}
    report = report_on(MODULE, tmp_path, Plan(board=BOARD, tool=TOOL, cuts=PLAN.cuts, robot=far))
    assert [(i.check, i.message) for i in report.issues] == [("plan", (
        f"wobjdata wBoard (probe.mod line {line_of(MODULE, 'wobjdata wBoard')}): its frame is at [940, -150, 50] mm "
        "in the base frame, 4063.08 mm and 0 deg from the plan's robot workobject (origin_mm [5000, 0, 0], yaw_deg 90); "
        "it must be within 0.01 mm and 0.0001 deg"))], report.issues
    turned = dict(far, workobject={"origin_mm": [940.0, -150.0, 50.0], "yaw_deg": 90.001})
    report = report_on(MODULE, tmp_path, Plan(board=BOARD, tool=TOOL, cuts=PLAN.cuts, robot=turned))
    assert [i.check for i in report.issues] == ["plan"] and "0.001 deg from the plan's" in report.issues[0].message


def test_a_move_without_its_work_object_is_named_as_one_in_wobj0(tmp_path):
    text = edited("MoveL c0001_001, vFeed15_0, z1, tGouge \\WObj:=wBoard;", "MoveL c0001_001, vFeed15_0, z1, tGouge;")
    report = report_on(text, tmp_path)
    assert [(i.check, i.message) for i in report.issues] == [("reference", (
        f"{line_with(text, 'MoveL c0001_001')}: MoveL c0001_001 has no \\WObj, so it runs in wobj0, the robot's base "
        "frame, not the board's; carve rapid writes \\WObj on every move"))], report.issues


# ---- zones in the wood, and targets against their plan frames (the third probe's gaps) ------------

@pytest.mark.parametrize("zone, offset", [("z5", "1.77"), ("z10", "1.77"), ("z200", "1.77")])
def test_a_zone_where_the_gouge_plunges_is_refused_with_how_far_it_rounds(zone, offset, tmp_path):
    """carve rapid stops (fine) at a cut's first frame: a zone there cuts the corner from the plunge
    into the cut, r sin(45 deg) / 2 from it, r no more than half the 10 mm to the next frame."""
    text = edited("MoveL c0001_000, vFeed15_0, fine,", f"MoveL c0001_000, vFeed15_0, {zone},")
    report = report_on(text, tmp_path)
    assert [(i.check, i.message) for i in report.issues] == [("zone", (
        f"robtarget c0001_000 (MoveL, {line_with(text, 'MoveL c0001_000')}): {zone} rounds the path {offset} mm off "
        "this target, 1 mm in the wood, where the path turns 90 deg; a zone in the wood may round it at most 0.5 mm "
        "(use fine or a smaller zone)"))], report.issues
    assert report_on(edited("MoveL c0001_000, vFeed15_0, fine,", "MoveL c0001_000, vFeed15_0, z1,"),
                     tmp_path).is_success()   # 0.354 mm: within the tolerance plans are judged to


def test_a_large_zone_where_a_cut_turns_in_the_wood_is_refused_and_a_small_one_passes(tmp_path):
    deeper = edited("c0001_001 := [[60, 100, -1]", "c0001_001 := [[60, 100, -5]")   # the path turns 43.6 deg there
    for zone, refused in (("z1", False), ("z5", True), ("z200", True)):
        text = edited("MoveL c0001_001, vFeed15_0, z1,", f"MoveL c0001_001, vFeed15_0, {zone},", deeper)
        zones = [i.message for i in report_on(text, tmp_path).issues if i.check == "zone"]
        assert bool(zones) == refused, (zone, zones)
    assert "z200 rounds the path 1 mm off this target, 5 mm in the wood, where the path turns 43.6 deg" in zones[0]


@pytest.mark.parametrize("old, new, message", [
    ("c0001_001 := [[60, 100, -1]", "c0001_001 := [[90, 100, -1]",
     "lies 30 mm from frame 1 of plan cut 'c1', at [60.000, 100.000, -1.000] mm in the work object; a frame's target "
     "must be within 0.01 mm of it"),
    ("c0001_002 := [[70, 100, -1]", "c0001_002 := [[70, 100, -1.5]", "lies 0.5 mm from frame 2 of plan cut 'c1'"),
    (ORIENTATION, ORIENTATION.replace("0, 0.8660254, 0, 0.5", "0, 0.8191520, 0, 0.5735764"),
     "holds the tool 10 deg off frame 1 of plan cut 'c1' (tool angle 30 deg, heading 0 deg); a frame's target must be "
     "within 0.01 deg of it"),
])
def test_given_the_plan_a_target_moved_or_turned_off_its_frame_is_refused(old, new, message, tmp_path):
    text = edited(old, new)
    report = report_on(text, tmp_path, PLAN)
    plan_issues = [i.message for i in report.issues if i.check == "plan"]
    assert len(plan_issues) == 1 and message in plan_issues[0], report.issues


def test_given_the_plan_a_board_line_of_another_thickness_is_refused(tmp_path):
    """Probe 13 chk_hdr_vs_plan: with --plan, a header naming a 400 mm board beside the plan's 40 mm passed."""
    board = MODULE.split("\n")[4]
    other = board.replace("40 mm thick", "400 mm thick").replace("lower than z -38 mm", "lower than z -398 mm")
    report = report_on(edited(board, other), tmp_path, PLAN)
    assert not report.is_success()
    assert [issue.message for issue in report.issues if issue.check == "floor"] == [
        "the program's Board line says its board is 400 mm thick, but the plan's board is 40 mm thick: the program "
        "was written for another board, or the plan given is not its plan"]
