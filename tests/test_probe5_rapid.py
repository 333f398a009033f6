"""check_rapid's rules for what the fifth outside probe slipped past it, or refused naming the wrong cause.

The modules are the fourth probe's two-cut program (``test_probe4_rapid``), edited as the fifth probe
edited it: a frame target moved across the board, a work object whose oframe moves every target while
its uframe still reads as the plan's. Each test asserts the one-line message and its check.
"""

import dataclasses

import pytest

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
