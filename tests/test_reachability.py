"""The robot's limits fed back into planning: bounds per frame, re-planning, and the plan's record."""

import json

import numpy as np
import pytest

from planner.cli import main
from planner.panel import PanelSettings, plan_panel
from planner.plan import Plan
from planner.reachability import RobotAwarePlanner, RobotCell, StrokePath, _nearest_run, angle_bounds
from planner.strategies import IdealGouge
from planner.stroke import StrokeRequest
from robot_model import Robot, WorkObject
from targets.io import load_target

ROBOT = Robot.load("irb1600-10-1.45")
FAR = WorkObject(origin_mm=(1500.0, -150.0, 50.0))
"""The default board pushed 560 mm further out: cutting along x, the 10/1.45 reaches nothing where the
board's y is below about 70 mm, only some tool angles where it is about 80 to 100 mm, every angle beyond."""


def _stroke(x_mm, y_mm=100.0, heading_deg=0.0):
    x, y = np.broadcast_arrays(np.asarray(x_mm, float), np.asarray(y_mm, float))
    n = x.size
    path = StrokePath(x.copy(), y.copy(), heading_deg, np.zeros(n))
    request = StrokeRequest(np.zeros(n), (np.arange(n) + 0.5) * 2.0, 2.0 * n, np.full(n, 1.5), np.full(n, 12.0),
                            np.full(n, 1.6), np.full(n, 2.0))
    return path, request


def test_the_nearest_run_of_working_angles_is_chosen():
    candidates = np.array([22.0, 24.0, 26.0, 28.0, 30.0, 32.0])
    works = np.array([True, True, False, False, True, True])
    assert _nearest_run(works, candidates, 23.0) == (22.0, 24.0)
    assert _nearest_run(works, candidates, 27.5) == (30.0, 32.0)
    assert _nearest_run(works, candidates, 40.0) == (30.0, 32.0)
    assert _nearest_run(np.zeros(6, bool), candidates, 30.0) is None


def _boundary_x(cell, y_mm=100.0):
    """A board x where some candidate tool angles reach and others do not (found by scanning)."""
    for x in np.arange(0.0, 300.0, 5.0):
        path, _ = _stroke([x], y_mm)
        works = [not cell.check(path, [a], [1.5]).issues for a in cell.candidate_angles_deg]
        if any(works) and not all(works):
            return x, np.array(works)
    pytest.skip("no frame on this board is reached at some tool angles and not others")


def test_a_frame_on_the_edge_of_reach_is_bounded_to_the_angles_that_reach_it():
    cell = RobotCell(ROBOT, workobject=FAR)
    x, works = _boundary_x(cell)
    candidates = np.asarray(cell.candidate_angles_deg)
    planned = candidates[~works][0]
    path, _ = _stroke([x])
    found = angle_bounds(cell, path, [planned], [1.5])
    assert found.failing == (0,)
    low, high = found.bounds_deg[0]
    inside = (candidates >= low) & (candidates <= high)
    assert inside.any() and works[inside].all()
    for angle in (low, high, 0.5 * (low + high)):
        assert not cell.check(path, [angle], [1.5]).issues, angle


def test_frames_that_pass_keep_the_whole_range_and_cost_nothing_more():
    cell = RobotCell(ROBOT)
    path, _ = _stroke(np.linspace(50.0, 150.0, 11))
    found = angle_bounds(cell, path, np.full(11, 30.0), np.full(11, 1.5))
    assert found.failing == () and found.reasons == {}
    assert np.all(found.bounds_deg == [cell.candidate_angles_deg[0], cell.candidate_angles_deg[-1]])


@pytest.mark.parametrize("angle_deg", [30.0, 58.0])
def test_a_stroke_running_out_of_reach_is_narrowed_or_cut_around_and_every_planned_frame_reaches(angle_deg):
    cell = RobotCell(ROBOT, workobject=FAR)
    path, request = _stroke(np.arange(0.0, 300.0, 10.0), y_mm=80.0)
    pieces = RobotAwarePlanner(IdealGouge(angle_deg, 20.0), cell).plan(request, path)
    covered = np.sort(np.concatenate([p.frames for p in pieces]))
    assert covered.tolist() == list(range(request.n_frames))          # every frame accounted for once
    unreachable = [p for p in pieces if p.planned is None]
    assert unreachable and all(p.note.startswith("unreachable") and "out of reach" in p.note for p in unreachable)
    planned = [p for p in pieces if p.planned is not None]
    assert planned
    for piece in planned:
        report = cell.check(path.part(piece.frames), piece.planned.tool_angle_deg, piece.planned.depth_mm)
        assert report.is_success(), report.messages()


def test_the_learned_planner_is_re_solved_inside_the_bounds():
    from planner.api import load_bundle
    from planner.strategies import LearnedPlanner

    cell = RobotCell(ROBOT, workobject=FAR)
    x, works = _boundary_x(cell, y_mm=100.0)
    path, request = _stroke(x + np.arange(-8.0, 9.0, 2.0))
    pieces = RobotAwarePlanner(LearnedPlanner(load_bundle()), cell).plan(request, path)
    for piece in pieces:
        if piece.planned is not None:
            assert cell.check(path.part(piece.frames), piece.planned.tool_angle_deg,
                              piece.planned.depth_mm).is_success()
    assert any("narrowed" in p.note or "unreachable" in p.note for p in pieces)


def test_the_plan_records_its_cell_and_rapid_writes_it_where_the_plan_was_checked(tmp_path, capsys):
    target = load_target("pattern:flutes", pixel_mm=2.0)
    cell = RobotCell(ROBOT, workobject=FAR)
    plan = plan_panel(target, "boolean", None, PanelSettings(workers=1, progress=False, robot=cell)).plan
    assert plan.robot == {"variant": "irb1600-10-1.45", "workobject": {"origin_mm": [1500.0, -150.0, 50.0],
                                                                       "yaw_deg": 90.0}}
    assert any(note["action"] == "unreachable" for note in plan.notes)
    path = plan.save(tmp_path / "far.json")
    assert Plan.load(path).robot == plan.robot
    assert main(["rapid", str(path), "--out", str(tmp_path / "far.mod")]) == 0
    assert main(["check-rapid", str(tmp_path / "far.mod")]) == 0
    # the same plan written for a board placed elsewhere is checked there, and refused
    assert main(["rapid", str(path), "--out", str(tmp_path / "near.mod"), "--board-origin-mm", "1560", "-150", "50"]) == 1
    assert "out of reach" in capsys.readouterr().err
    assert not (tmp_path / "near.mod").exists()


def test_a_malformed_robot_record_is_refused_naming_it(tmp_path):
    target = load_target("pattern:flutes", pixel_mm=4.0)
    plan = plan_panel(target, "boolean", None, PanelSettings(workers=1, progress=False)).plan
    data = plan.to_dict() | {"robot": {"variant": "irb1600-10-1.45", "workobject": {"origin_mm": ["a", 0, 0]}}}
    (tmp_path / "bad.json").write_text(json.dumps(data))
    assert main(["rapid", str(tmp_path / "bad.json"), "--out", str(tmp_path / "bad.mod")]) == 1
    assert not (tmp_path / "bad.mod").exists()


def test_plan_without_the_robot_records_none(tmp_path):
    assert main(["plan", "--target", "pattern:flutes", "--pixel-mm", "4", "--planner", "boolean", "--robot", "none",
                 "--out", str(tmp_path / "p.json")]) == 0
    assert "robot" not in json.loads((tmp_path / "p.json").read_text())
