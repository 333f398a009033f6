"""A plan is checked against its own board and tool as it is read, by every command (issue 14, item 2)."""

import copy
import json
import subprocess
import sys

import pytest

from planner.errors import PlannerError
from planner.plan import BOARD_FLOOR_MM, Plan

FRAMES = [{"x_mm": 50.0 + 5 * k, "y_mm": 100.0, "heading_deg": 0.0, "s_mm": 2.5 + 5 * k, "grain_angle_deg": 0.0,
           "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": 15.0, "target_length_mm": 20.0} for k in range(4)]
PLAN = {"version": 1, "board": {"length_mm": 300.0, "width_mm": 200.0, "thickness_mm": 40.0,
                                "grain_direction_deg": 0.0, "species": "lime"},
        "tool": {"name": "gouge", "width_mm": 16.0, "radius_mm": 10.0},
        "cuts": [{"id": "c1", "pass": 0, "frames": FRAMES}]}


def changed(edit):
    plan = copy.deepcopy(PLAN)
    edit(plan)
    return plan


@pytest.mark.parametrize("edit, reason", [
    (lambda p: p["cuts"][0]["frames"][2].update(surface_mm=99.0),   # a cut deeper than the gouge: test_probe5_inputs
     "frame 2 of cut 'c1' cuts 100 mm below the board's top; the board is 40 mm thick and a cut must leave 2 mm"),
    (lambda p: p["cuts"][0]["frames"][1].update(surface_mm=38.5),
     "frame 1 of cut 'c1' cuts 39.5 mm below the board's top"),
    (lambda p: p["board"].update(thickness_mm=0.1), "frame 0 of cut 'c1' cuts 1 mm below the board's top; the board "
                                                    "is 0.1 mm thick"),
    (lambda p: p["board"].update(length_mm=-60.0), "length_mm in plan board is -60.0; it must be > 0 and <= 5000 mm"),
    (lambda p: p["cuts"][0]["frames"].reverse(), "s_mm in frame 1 of cut 'c1' is 12.5, not past frame 0's 17.5"),
    (lambda p: p.update(version=True), "plan version is True; this release reads version 1"),
    (lambda p: p["board"].update(species="unobtainium"), "species in plan board is 'unobtainium'; it must be one of"),
    (lambda p: p["tool"].update(radius_mm=0.0), "radius_mm in plan tool is 0.0; it must be > 0"),
])
def test_a_plan_at_odds_with_its_board_is_refused_as_it_is_read(edit, reason):
    with pytest.raises(PlannerError) as refused:
        Plan.from_dict(changed(edit))
    assert reason in str(refused.value)


def test_the_floor_is_the_only_limit_of_the_edges_depth_below_the_top():
    deepest = PLAN["board"]["thickness_mm"] - BOARD_FLOOR_MM   # the cut into its surface is held to the gouge
    Plan.from_dict(changed(lambda p: (p["cuts"][0].update({"pass": 1}),   # a later pass meets a carved surface
                                      p["cuts"][0]["frames"][0].update(surface_mm=deepest - 1.0))))


@pytest.mark.parametrize("command", [["rapid", "--out", "{folder}/p.mod"], ["check-rapid", "{folder}/p.mod", "--plan"],
                                     ["evaluate", "--target", "pattern:flutes"]])
def test_every_command_refuses_a_plan_100_mm_into_a_40_mm_board(tmp_path, command):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(changed(lambda p: p["cuts"][0]["frames"][2].update(surface_mm=99.0))))
    (tmp_path / "p.mod").write_text("MODULE p\nENDMODULE\n")
    argv = [a.format(folder=tmp_path) for a in command]
    argv = argv[:1] + ([str(path)] if argv[0] != "check-rapid" else []) + argv[1:] + \
        ([str(path)] if argv[0] == "check-rapid" else [])
    done = subprocess.run([sys.executable, "-m", "planner.cli", *argv], capture_output=True, text=True, timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 1 and len(lines) == 1, done.stderr
    assert "cuts 100 mm below the board's top" in lines[0]
    assert (tmp_path / "p.mod").read_text() == "MODULE p\nENDMODULE\n"   # nothing written over it


@pytest.mark.parametrize("change, reason", [
    ({"thickness_mm": 6.0}, "the plan's board thickness_mm is 40 but the target's is 6"),
    ({"grain_direction_deg": 90.0}, "the plan's board grain_direction_deg is 0 but the target's is 90"),
    ({"species": "oak"}, "the plan's board species is 'lime' but the target's is 'oak'"),
])
def test_evaluate_refuses_a_target_on_another_board_than_the_plans(change, reason):
    """The third probe's case: a plan for 40 mm lime with the grain along x, judged on 6 mm oak across it."""
    from dataclasses import replace

    from planner.api import plan_target
    from planner.evaluate import evaluate_plan

    carving = plan_target("pattern:flutes", pixel_mm=4.0, planner="boolean", workers=1, robot=None)
    other = replace(carving.target, board=replace(carving.target.board, **change))
    with pytest.raises(PlannerError, match=reason):
        evaluate_plan(carving.plan, other)
    assert evaluate_plan(carving.plan, replace(carving.target, board=replace(carving.target.board, wood_seed=7)))
