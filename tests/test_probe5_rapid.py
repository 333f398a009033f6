"""check_rapid's rules for what the fifth outside probe slipped past it, or refused naming the wrong cause.

The modules are the fourth probe's two-cut program (``test_probe4_rapid``), edited as the fifth probe
edited it: a frame target moved across the board, a work object whose oframe moves every target while
its uframe still reads as the plan's, a main that moves nothing, data of a type the checker does not
read, a program named .prg or .sys, a part of a program checked alone or a part that is a pipe, and a
board thickness given beside a plan of another; a robconf out of range or not whole, blamed on the
pose; two statements on a line, a tab or a lower-case keyword, blamed by rapidchecker on indentation
or a missing ';'; and a fan of calls ending in a move. Each test asserts the one-line message and its
check.
"""

import dataclasses
import os
import re
import time

import pytest

from planner.cli import main
from planner.rapid.calls import MAX_RUN_CALLS
from planner.rapid.checker import check_rapid
from planner.rapid.reader import RapidSyntaxError
from planner.rapid.writer import RapidSettings, rapid_program
from rapid_edits import line_of, replaced_once, report_on
from test_probe4_rapid import MODULE, PLAN

CELL = {"variant": "irb1600-10-1.45", "workobject": {"origin_mm": [940.0, -150.0, 50.0], "yaw_deg": 90.0}}
PLAN_IN_CELL = dataclasses.replace(PLAN, robot=CELL)
IDENTITY_OFRAME = "[[0, 0, 0], [1, 0, 0, 0]]];"


def edited(old: str, new: str, text: str = MODULE) -> str:
    return replaced_once(old, new, text)


def issues(report) -> list:
    return [(issue.check, issue.message) for issue in report.issues]


# ---- frame targets against the plan ----------------------------------------------------------------

def test_a_frame_target_moved_across_the_board_is_refused_naming_both_positions(tmp_path):
    text = edited("c0001_001 := [[60, 100, -1]", "c0001_001 := [[160, 100, -1]")
    report = report_on(text, tmp_path, PLAN)
    line = line_of(text, "MoveL c0001_001")
    assert issues(report)[0] == ("plan", f"robtarget c0001_001 (MoveL, probe.mod line {line}): at [160.000, 100.000, "
                                         "-1.000] mm, lies 100 mm from frame 1 of plan cut 'c1', at [60.000, 100.000, "
                                         "-1.000] mm in the work object; a frame's target must be within 0.01 mm of "
                                         "it")


# ---- the work object -------------------------------------------------------------------------------

@pytest.mark.parametrize("plan", [PLAN, PLAN_IN_CELL], ids=["plan without a cell", "plan in its cell"])
@pytest.mark.parametrize("oframe, off", [("[[0, 0, -30], [1, 0, 0, 0]]];", "30 mm and 0 deg"),
                                         ("[[0, 0, 0], [0, 1, 0, 0]]];", "0 mm and 180 deg")])
def test_given_the_plan_an_oframe_that_moves_the_targets_is_refused_as_the_oframe(plan, oframe, off, tmp_path):
    report = report_on(edited(IDENTITY_OFRAME, oframe), tmp_path, plan)
    line = line_of(MODULE, "wobjdata wBoard")
    assert issues(report)[0] == ("plan", f"wobjdata wBoard (probe.mod line {line}): its oframe moves the object frame "
                                         f"{off} off its uframe, and every target with it; carve rapid writes the "
                                         "board's place as the uframe and the oframe as the identity, so it must be "
                                         "within 0.01 mm and 0.0001 deg of it")


def test_a_uframe_off_the_plans_cell_is_named_as_the_uframe_beside_a_moved_oframe(tmp_path):
    text = edited(IDENTITY_OFRAME, "[[0, 0, 30], [1, 0, 0, 0]]];", edited("[[940, -150, 50]", "[[940, -150, 20]"))
    found = [message for _, message in issues(report_on(text, tmp_path, PLAN_IN_CELL))]
    assert len(found) == 2 and "its oframe moves the object frame 30 mm" in found[0]
    assert "its uframe is at [940, -150, 20] mm in the base frame, 30 mm and 0 deg from the plan's robot" in found[1]


@pytest.mark.parametrize("plan, said", [
    (PLAN, "where the plan puts the tool in the work object (whose place in the cell is not compared: the plan names "
           "no robot cell)"),
    (PLAN_IN_CELL, "where the plan puts the tool in the work object, which is the plan's robot cell")])
def test_the_summary_says_whether_the_work_object_was_held_to_the_plans_cell(plan, said, tmp_path):
    report = report_on(MODULE, tmp_path, plan)
    assert report.is_success() and said in report.summary(), report.summary()


# ---- programs with nothing to check, or not a program ----------------------------------------------

CALLS = "    Cut0001;\n    Cut0002;\n"


@pytest.mark.parametrize("old", ["    ConfJ \\On;\n    ConfL \\On;\n" + CALLS, CALLS], ids=["empty", "calling nothing"])
def test_a_main_that_runs_no_move_is_refused(old, tmp_path):
    text = edited(old, "")
    assert issues(report_on(text, tmp_path)) == [("structure", (
        f"PROC main (probe.mod line {line_of(text, 'PROC main')}) runs no move (MoveL or MoveJ), in itself or through "
        "its calls: there is nothing to check; a program carve rapid writes runs every cut of its plan"))]


@pytest.mark.parametrize("declaration, kind", [("CONST foodata junk := [1, 2];", "foodata"),
                                               ("VAR num count := 3;", "num")])
def test_a_declaration_of_a_type_the_checker_does_not_read_is_refused(declaration, kind, tmp_path):
    text = edited("  CONST speeddata vAir", f"  {declaration}\n  CONST speeddata vAir")
    name = declaration.split()[2]
    assert issues(report_on(text, tmp_path)) == [("data", (
        f"{kind} {name} (probe.mod line {line_of(text, declaration)}): {kind} is no data type this checker reads; "
        "carve rapid declares only robtarget, speeddata, tooldata, wobjdata, zonedata"))]


@pytest.mark.parametrize("suffix", [".prg", ".sys", ""])
def test_a_program_not_named_mod_is_refused_naming_its_suffix(suffix, tmp_path):
    path = tmp_path / f"probe{suffix}"
    path.write_text(MODULE, encoding="utf-8")
    kind = f"a {suffix} file" if suffix else "a file without a suffix"
    with pytest.raises(RapidSyntaxError, match=rf"^probe{re.escape(suffix)} is {kind}; check-rapid reads a program "
                                               r"as carve rapid writes it, FILE\.mod and its parts FILE_2\.mod"):
        check_rapid(path)


def parts_of_a_split_program(folder) -> list:
    return rapid_program(PLAN, "prog", settings=RapidSettings(max_lines=40)).write(folder / "prog.mod")


def test_a_part_checked_alone_is_refused_naming_the_program_to_check(tmp_path):
    main, part = parts_of_a_split_program(tmp_path)
    assert check_rapid(main).is_success()
    assert issues(check_rapid(part)) == [("structure", (
        "prog_2.mod is part 2 of program prog (its '! Part 2 of program' line), which main in prog.mod calls: check "
        "prog.mod, which reads its parts"))]


def test_a_part_that_is_a_pipe_is_refused_as_a_pipe_not_left_out(tmp_path):
    main, part = parts_of_a_split_program(tmp_path)
    part.unlink()
    os.mkfifo(part)
    with pytest.raises(RapidSyntaxError, match=r"^RAPID module .*prog_2\.mod is a pipe, not a file"):
        check_rapid(main)


def test_a_thickness_given_beside_a_plan_of_another_is_refused_naming_both(tmp_path):
    report = report_on(MODULE, tmp_path, PLAN, board_thickness_mm=60.0)
    assert issues(report) == [("floor", "the board's thickness is given as 60 mm (--board-thickness-mm), but the "
                                        "plan's board is 40 mm thick, so which floor the targets are held to is "
                                        "ambiguous: give the plan's thickness, or leave it out")]
    assert report_on(MODULE, tmp_path, PLAN, board_thickness_mm=40.0).is_success()


def test_the_cli_refuses_both_thicknesses_in_one_line(tmp_path, capsys):
    (tmp_path / "probe.mod").write_text(MODULE, encoding="utf-8")
    PLAN.save(tmp_path / "plan.json")
    assert main(["check-rapid", str(tmp_path / "probe.mod"), "--plan", str(tmp_path / "plan.json"),
                 "--board-thickness-mm", "60"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "given as 60 mm (--board-thickness-mm), but the plan's board is 40 mm thick" in err


# ---- messages that named the wrong cause -----------------------------------------------------------

TARGET = "c0001_001 := [[60, 100, -1], [0, 0.8660254, 0, 0.5], [-1, 0, 0, 0]"


@pytest.mark.parametrize("robconf, message", [
    ("[-1, 0, 0, 9]", "robconf cfx is 9; it must be 0 to 7, one of the eight arm configurations ABB numbers for the "
                      "IRB 1600"),
    ("[-1, 0, 0, -1]", "robconf cfx is -1; it must be 0 to 7, one of the eight arm configurations ABB numbers for the "
                       "IRB 1600"),
    ("[-1, 0, 0.5, 0]", "robconf cf6 is 0.5; cf1, cf4, cf6 and cfx must be whole numbers"),
    ("[-1, 0, TRUE, 0]", "robconf is [-1, 0, TRUE, 0]; a robtarget's robconf must be [cf1, cf4, cf6, cfx], four whole "
                         "numbers"),
    ("[-1, 0, 0]", "robconf is [-1, 0, 0]; a robtarget's robconf must be [cf1, cf4, cf6, cfx], four whole numbers"),
])
def test_a_bad_robconf_is_named_as_such_not_as_a_pose_out_of_reach(robconf, message, tmp_path):
    text = edited(TARGET, TARGET.replace("[-1, 0, 0, 0]", robconf))
    assert issues(report_on(text, tmp_path)) == [("data", f"robtarget c0001_001 (probe.mod line "
                                                          f"{line_of(text, 'c0001_001 :=')}) {message}")]


@pytest.mark.parametrize("old, new, message", [
    ("    Cut0001;\n", "    Cut0001; Cut0001;\n",
     "'Cut0001' after the ';' that ends Cut0001 on the same line; carve rapid writes one statement or declaration a "
     "line (rapidchecker would name the second as badly indented) (column 14)"),
    ("  CONST speeddata vAir := [100, 500, 5000, 1000];", "  CONST speeddata vAir := [100, 500, 5000, 1000]; CONST",
     "'CONST' after the ';' that ends the declaration of vAir on the same line; carve rapid writes one statement or "
     "declaration a line (rapidchecker would name the second as badly indented) (column 51)"),
    ("    MoveL c0001_000", "\tMoveL c0001_000",
     "a tab in the indentation; carve rapid indents with spaces, two a level (rapidchecker counts a tab as 8 columns, "
     "and would name it as bad indentation) (column 1)"),
    ("  ENDPROC", "  EndProc",
     "'EndProc' is the keyword ENDPROC not in upper case; carve rapid writes keywords in upper case, the only case "
     "rapidchecker reads them in (column 3)"),
])
def test_line_structure_the_grammar_check_blames_on_indentation_is_named_by_the_reader_first(old, new, message,
                                                                                            tmp_path):
    text = edited(old, new)
    found = issues(report_on(text, tmp_path))
    assert found[0] == ("syntax", f"probe.mod line {line_of(text, new.lstrip())}: syntax: {message}"), found


def test_a_statement_over_two_lines_is_still_read(tmp_path):
    text = edited("    MoveL c0001_000, vFeed15_0, fine,", "    MoveL c0001_000, vFeed15_0,\n      fine,")
    report = report_on(text, tmp_path)
    assert report.is_success(), report.summary()


# ---- calls in a wide fan-out -----------------------------------------------------------------------

def test_a_fan_of_calls_ending_in_a_move_is_refused_by_the_call_bound_in_one_line(tmp_path):
    """Thirty routines each calling the next three times, the last one moving: 3^29 moves from 2 kB."""
    fan = "".join(f"  PROC Fan{k}()\n" + f"    Fan{k + 1};\n" * 3 + "  ENDPROC\n\n" for k in range(29))
    fan += "  PROC Fan29()\n    MoveL c0001_000, vFeed15_0, fine, tGouge \\WObj:=wBoard;\n  ENDPROC\n\n"
    text = edited("\n  PROC Cut0001()", "\n" + fan + "  PROC Cut0001()", edited(CALLS, "    Fan0;\n" + CALLS))
    started = time.perf_counter()
    found = issues(report_on(text, tmp_path))
    assert time.perf_counter() - started < 10.0
    assert found == [("structure", f"PROC main calls Fan0, call 1 from main, and Fan0 makes more than {MAX_RUN_CALLS} "
                                   f"calls in turn; the checker follows at most {MAX_RUN_CALLS} calls from main, and "
                                   "checks no move")]


@pytest.mark.parametrize("name", ["carving.prg", "carving.sys", "carving"])
def test_carve_rapid_writes_only_what_check_rapid_reads(tmp_path, capsys, name):
    plan_path = tmp_path / "plan.json"
    PLAN.save(plan_path)
    assert main(["rapid", str(plan_path), "--out", str(tmp_path / name)]) != 0
    assert f"--out {tmp_path / name} is not named .mod" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]
