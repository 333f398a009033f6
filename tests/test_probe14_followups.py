"""What the fixes of probe 14 brought up (issue 14): the Python API's RAPID writer wrote a plan in the default
cell whatever cell the plan was checked in."""

import pytest

from planner.api import plan_target
from planner.reachability import RobotCell
from planner.rapid.checker import check_rapid
from planner.rapid.writer import rapid_program, write_rapid
from robot_model import Robot, WorkObject
from targets.patterns import pattern


@pytest.fixture(scope="module")
def plan_in_another_cell():
    cell = RobotCell(Robot.load("irb1600-10-1.45"), workobject=WorkObject((900.0, -120.0, 60.0), 90.0))
    return plan_target(pattern("groove", pixel_mm=4.0), planner="boolean", robot=cell).plan


def test_write_rapid_writes_a_plan_in_its_own_cell_by_default(plan_in_another_cell, tmp_path):
    program = write_rapid(plan_in_another_cell, tmp_path / "cut.mod")
    text = (tmp_path / "cut.mod").read_text()
    assert "[900,-120,60]" in text.replace(" ", "") and program.cuts
    assert check_rapid(tmp_path / "cut.mod").is_success()


def test_a_cell_given_still_overrides_the_plans(plan_in_another_cell):
    moved = rapid_program(plan_in_another_cell, "cut", workobject=WorkObject((940.0, -150.0, 50.0), 90.0))
    assert "[940,-150,50]" in moved.modules[0].replace(" ", "")


def test_a_target_name_too_long_for_the_file_system_is_refused_in_a_short_line(capsys, tmp_path):
    from cli_refusal import refusal

    message = refusal(["plan", "--target", "pattern:" + "x" * 100_000, "--planner", "boolean",
                       "--out", tmp_path / "p.json"], capsys)
    assert len(message) < 400 and "pattern" in message
    message = refusal(["target", tmp_path / ("y" * 300 + ".npy"), "--pixel-mm", "4", "--out", tmp_path / "t.npy"],
                      capsys)
    assert len(message) < 400 and "File name too long" in message
    assert list(tmp_path.iterdir()) == []
