"""What the third outside probe slipped past the plan and board-line checks (issue 14), each refused in one line."""

import copy

import pytest

from planner.errors import PlannerError
from planner.plan import Cut, Plan
from planner.rapid.writer import rapid_program
from rapid_edits import report_on

BOARD = {"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0, "grain_direction_deg": 0.0, "species": "lime"}
TOOL = {"name": "gouge-9-20", "width_mm": 20.0, "radius_mm": 10.0}
FRAMES = tuple({"x_mm": x, "y_mm": 100.0, "heading_deg": 0.0, "s_mm": x - 45.0, "grain_angle_deg": 0.0,
                "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": 15.0, "target_length_mm": 30.0}
               for x in (50.0, 55.0, 60.0, 65.0, 70.0))
PLAN = Plan(board=BOARD, tool=TOOL, cuts=(Cut("c1", 0, FRAMES),))
MODULE = rapid_program(PLAN, "probe").modules[0]
BOARD_LINE = "  ! Board: 300 x 200 mm, 40 mm thick, lime; no target is lower than z -38 mm in wBoard."


def checked(text, tmp_path, **options):
    return report_on(text, tmp_path, **options)


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace(BOARD_LINE, BOARD_LINE.replace("40 mm thick", "\u0664\u0660\u0660 mm thick")),
     "probe.mod line 5: the '! Board:' line does not name the thickness as carve rapid writes it"),
    (lambda t: t.replace(BOARD_LINE + "\n", "").replace("  PROC main()\n", "  PROC main()\n" +
                                                          BOARD_LINE.replace("40 mm", "400 mm") + "\n"),
     "a '! Board:' line after the header; carve rapid writes it among the module's opening comments"),
])
def test_a_board_line_in_other_digits_or_out_of_the_header_is_not_read_as_the_board(edit, message, tmp_path):
    assert BOARD_LINE in MODULE
    report = checked(edit(MODULE), tmp_path)
    assert [i.check for i in report.issues] == ["structure"] and message in report.issues[0].message, report.issues
    assert report.floor is None


def test_the_written_board_line_still_sets_the_floor(tmp_path):
    report = checked(MODULE, tmp_path)
    assert report.is_success() and report.floor == (40.0, "the program's Board line")


def plan_dict(frames):
    """A plan of one cut, of pass 1: it meets a surface carved before (a pass-0 cut meets the board's top)."""
    return {"version": 1, "board": BOARD, "tool": TOOL, "cuts": [{"id": "c1", "pass": 1, "frames": list(frames)}]}


def test_a_dive_steeper_than_the_shaft_is_refused_and_a_gentle_one_read():
    frames = copy.deepcopy(list(FRAMES))
    frames[2]["surface_mm"] = 36.9   # the probe's pit: 36.9 mm down over 5 mm (as a chip, past the gouge)
    with pytest.raises(PlannerError, match=r"frame 2 of cut 'c1' goes 36.9 mm deeper than frame 1 over 5 mm, a 82.3 deg "
                                           r"dive; the edge may go down at most at the tool angle, 30 deg"):
        Plan.from_dict(plan_dict(frames))
    frames[2]["surface_mm"] = 2.5    # 26.6 deg, within the 30 deg shaft
    assert Plan.from_dict(plan_dict(frames)).n_frames == 5


def test_carve_rapid_neither_removes_nor_overwrites_a_file_that_is_no_part_of_its_program(tmp_path):
    """The third probe's case: an unrelated prog_2.mod beside --out prog.mod was removed as a stale part."""
    from planner.rapid.writer import RapidSettings

    mine = tmp_path / "prog_2.mod"
    mine.write_text("MODULE mine\n  ! my own routines\nENDMODULE\n")
    with pytest.raises(PlannerError, match=r"prog_2.mod is named as part 2 of the program prog.mod but is no part "
                                           r"carve rapid wrote"):
        rapid_program(PLAN, "prog").write(tmp_path / "prog.mod")
    assert mine.read_text().startswith("MODULE mine") and not (tmp_path / "prog.mod").exists()
    # Parts the writer wrote for a longer program are still written over, or removed when stale.
    long_cuts = tuple(Cut(f"c{k}", 0, FRAMES) for k in range(6))
    mine.unlink()
    longer = rapid_program(Plan(board=BOARD, tool=TOOL, cuts=long_cuts), "prog", settings=RapidSettings(max_lines=100))
    assert len(longer.write(tmp_path / "prog.mod")) > 2
    assert rapid_program(PLAN, "prog").write(tmp_path / "prog.mod") == [tmp_path / "prog.mod"]
    assert not mine.exists()


def test_many_distinct_line_forms_are_refused_not_half_checked_and_names_or_signs_make_no_form(tmp_path):
    """The third probe's 6000 declarations, differing in their names' letters and their numbers' signs, took
    rapidchecker past two minutes; they are one form now. Truly distinct forms past the bound are refused."""
    from planner.rapid.same_form import first_of_each_form

    lines = [f"  CONST num k{chr(97 + k % 26)}{chr(97 + k // 26 % 26)} := {'-' if k % 2 else ''}{k}.5;"
             for k in range(600)]
    reduced, blanked = first_of_each_form("\n".join(["MODULE m", *lines, "ENDMODULE"]))
    assert blanked == 599
    distinct = [f"  CONST num k{k} := 1" + " + 1" * k + ";" for k in range(700)]
    text = MODULE.replace("  PROC main()", "\n".join(distinct) + "\n  PROC main()", 1)
    report = checked(text, tmp_path)
    assert any("moves of distinct forms, about 7" in i.message and "s of rapidchecker's grammar, more than the 60 s a "
               "module may ask: split the module" in i.message for i in report.issues), report.issues


def test_a_board_line_edited_to_a_thicker_board_is_at_odds_with_itself(tmp_path):
    """The third probe's lie: 400 mm thick, the line's own lowest target still z -38 mm, a target at -100 mm."""
    text = MODULE.replace(BOARD_LINE, BOARD_LINE.replace("40 mm thick", "400 mm thick"))
    report = checked(text, tmp_path)
    assert [(i.check, i.message) for i in report.issues] == [("structure", (
        "probe.mod line 5: the '! Board:' line says 400 mm thick, which puts the floor at z -398 mm, but also that no "
        "target is lower than z -38 mm; the line is at odds with itself, so no floor is read from it"))]


def test_a_tool_of_no_weight_is_refused(tmp_path):
    text = MODULE.replace("[1.2, [0, 0, 70]", "[1E-30, [0, 0, 70]")
    assert "[1E-30, [0, 0, 70]" in text
    messages = [i.message for i in checked(text, tmp_path).issues]
    assert any("the load's mass is 1e-30 kg, under the 0.01 kg any carving tool weighs" in m for m in messages), messages


@pytest.mark.parametrize("argv, message", [
    (["demo", "--out", "{file}"], "--out {file} is a file, not a folder; the demo writes its plan, program and report"),
    (["plan", "--target", "{folder}", "--out", "{folder}/p.json"], "target {folder} is a folder, not a file"),
])
def test_refusals_name_the_real_cause(argv, message, tmp_path, capsys):
    """The third probe's misleading refusals: 'File exists' for a demo --out that is a file, 'a file with no
    suffix' for a target that is a folder."""
    from planner.cli import main

    (tmp_path / "f").write_text("x")
    names = {"file": tmp_path / "f", "folder": tmp_path}
    assert main([a.format(**names) for a in argv]) == 1
    assert message.format(**names) in capsys.readouterr().err


def test_a_dataset_number_that_underflows_is_shown_as_written(tmp_path, capsys):
    """The third probe's 1e-400 feed, refused as 'is 0.0': the message now shows what the file says."""
    from planner.cli import main

    path = tmp_path / "d.csv"
    path.write_text("session,cut_id,frame,tool_angle_deg,grain_angle_deg,feed_mm_s,target_depth_mm,target_length_mm,"
                    "s_mm,depth_mm,width_mm,length_mm,force_n,tool_damaging,material_removal\n"
                    "human,c0,0,30,0,1e-400,2,100,25,2,10,100,50,0,1\n"
                    "human,c0,1,30,0,1e-400,2,100,75,2,10,100,50,0,1\n")
    assert main(["dataset", str(path)]) == 1
    assert "feed_mm_s in row 1 (line 2 of" in (err := capsys.readouterr().err) and \
        "is '1e-400' (0.0 as read: smaller than any double holds); it must be in [0.1, 7000] mm/s" in err, err


def test_a_program_with_its_work_object_turned_over_stops_solving_after_the_bound(tmp_path):
    """The fourth probe's case: an oframe turned 180 deg about x left every target unreachable, and each
    took a full search; 191 moves took 34 s of CPU."""
    import time

    from planner.rapid.reach import MAX_UNSOLVED_MOVES

    cuts = tuple(Cut(f"c{k}", 0, tuple(dict(f, y_mm=40.0 + 10.0 * k) for f in FRAMES)) for k in range(12))
    text = rapid_program(Plan(board=BOARD, tool=TOOL, cuts=cuts), "probe").modules[0]
    turned = text.replace("[[0, 0, 0], [1, 0, 0, 0]]];", "[[0, 0, 0], [0, 1, 0, 0]]];", 1)
    assert turned != text
    start = time.perf_counter()
    report = checked(turned, tmp_path)
    assert time.perf_counter() - start < 60.0
    assert report.issues[-1].message.endswith(
        f"more moves not solved: {MAX_UNSOLVED_MOVES} targets before them have no joint solution, so the program "
        "fails whatever they do"), report.issues[-3:]
    assert len(report.issues) <= MAX_UNSOLVED_MOVES + 1


def test_a_module_declaring_its_own_z1_is_held_to_its_declaration(tmp_path):
    """The fourth probe's shadowed zone: 'CONST zonedata z1 := [FALSE, 100, ...]' was read as the controller's
    1 mm z1. Declared, it is the module's own, and 100 mm where the gouge plunges rounds far off the path."""
    text = MODULE.replace("  CONST speeddata vAir", "  CONST zonedata z1 := [FALSE, 100, 150, 150, 15, 150, 15];\n"
                                                     "  CONST speeddata vAir", 1)
    text = text.replace("MoveL c0001_000, vFeed15_0, fine,", "MoveL c0001_000, vFeed15_0, z1,", 1)
    zones = [i.message for i in checked(text, tmp_path).issues if i.check == "zone"]
    assert zones and "z1 rounds the path" in zones[0], zones


def test_a_speed_too_slow_to_finish_is_refused(tmp_path):
    text = MODULE.replace("CONST speeddata vFeed15_0 := [15,", "CONST speeddata vFeed15_0 := [1E-30,", 1)
    assert text != MODULE
    messages = [i.message for i in checked(text, tmp_path).issues if i.check == "speed"]
    assert any("v_tcp is 1e-30 mm/s; it must be in [0.1, 250] mm/s" in m for m in messages), messages
