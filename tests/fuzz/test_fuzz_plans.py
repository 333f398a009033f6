"""Fuzzing the plan readers (contract 2): ``Plan.from_dict``, ``Plan.load``, the plan's robot cell,
the workshop's ``execute_plan``, ``rapid_program`` and ``carve rapid``, on plans mutated
structurally and byte by byte.

Each input starts as a small valid plan (one to three cuts of a few frames along the grain)
and is then changed: values replaced by every wrong type, NaN, infinities, integers too big
for a float, keys deleted or renamed, lists made thousands long or nested deep; the file's
text is also damaged, nested thousands deep, or given numbers of thousands of digits. A plan
that loads must save and load back the same; ``carve rapid`` must leave a whole program or no file.
"""

import contextlib
import io
import json
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import strategies as st

from fuzz_inputs import damaged, mutated_json
from fuzz_harness import TIME_LIMIT_S, read_or_refuse, record, run_fuzz, time_limit
from nets.workshop.plan_execution import execute_plan
from planner.cli import main
from planner.plan import Plan
from planner.rapid.writer import DEFAULT_ROBOT, rapid_program
from planner.reachability import RobotCell
from robot_model import Robot


@st.composite
def valid_plans(draw):
    """A plan of contract 2: cuts along x (with the grain) on a 300 x 200 mm lime board."""
    cuts = []
    for c in range(draw(st.integers(1, 3))):
        y = draw(st.floats(20, 180))
        x0 = draw(st.floats(10, 200))
        frames = [{"x_mm": x0 + 5.0 * f, "y_mm": y, "heading_deg": 0.0, "s_mm": 5.0 * f, "grain_angle_deg": 0.0,
                   "tool_angle_deg": draw(st.floats(15, 40)), "depth_mm": draw(st.floats(0.2, 3)),
                   "feed_mm_s": draw(st.floats(2, 30)), "target_length_mm": 20.0,
                   "predicted": {"depth_mm": 1.0, "p_success": 0.9}}
                  for f in range(draw(st.integers(1, 4)))]
        cuts.append({"id": f"p0-c{c:04d}", "pass": 0, "frames": frames})
    plan = {"version": 1, "units": {"length": "mm", "angle": "deg", "time": "s", "force": "N"},
            "board": {"length_mm": 300, "width_mm": 200, "thickness_mm": 40, "grain_direction_deg": 0,
                      "species": draw(st.sampled_from(["lime", "oak", "pine"]))},
            "tool": {"name": "gouge-9-20", "width_mm": 20, "radius_mm": 10}, "cuts": cuts}
    if draw(st.booleans()):   # the robot cell the plan was checked in, which carve rapid reads back
        plan["robot"] = {"variant": draw(st.sampled_from(["irb1600-10-1.45", "irb1600-6-1.2"])),
                         "workobject": {"origin_mm": [940.0, -150.0, 50.0], "yaw_deg": 90.0}}
    return plan


def mutated_plans(max_changes: int = 3):
    return valid_plans().flatmap(lambda plan: mutated_json(plan, max_changes))


def _text(document) -> str:
    return json.dumps(document, allow_nan=True)


@st.composite
def plan_files(draw):
    """The text of a mutated plan, its bytes sometimes damaged, nested thousands deep or given a huge number."""
    text = _text(draw(mutated_plans()))
    kind = draw(st.sampled_from(["as is", "bytes", "deep", "digits", "bom"]))
    if kind == "deep":
        return ("[" * 100_000 + "]" * 100_000).encode()
    if kind == "digits":
        return text.replace('"length_mm": 300', '"length_mm": 1' + "0" * 5000, 1).encode()
    if kind == "bom":
        return b"\xef\xbb\xbf" + text.encode()
    return draw(damaged(text.encode())) if kind == "bytes" else text.encode()


def read_plan(document):
    plan, _ = read_or_refuse("plan (Plan.from_dict)", lambda: Plan.from_dict(document))
    if plan is not None:
        with tempfile.TemporaryDirectory() as name:
            again = Plan.load(plan.save(Path(name) / "plan.json"))
        assert again.to_dict() == json.loads(json.dumps(plan.to_dict()))


def load_plan_file(data):
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / "plan.json"
        path.write_bytes(data)
        read_or_refuse("plan file (Plan.load)", lambda: Plan.load(path))


def execute(document):
    execution, _ = read_or_refuse("plan into the workshop (execute_plan)", lambda: execute_plan(document))
    if execution is not None:
        assert math.isfinite(execution.cutting_time_s) and execution.cutting_time_s >= 0


def to_rapid(document):
    plan, _ = read_or_refuse("plan (Plan.from_dict)", lambda: Plan.from_dict(document))
    if plan is None:
        return
    cell, _ = read_or_refuse("plan robot cell (RobotCell.from_dict)",
                             lambda: RobotCell.from_dict(plan.robot) if plan.robot is not None else RobotCell(
                                 Robot.load(DEFAULT_ROBOT)))
    if cell is not None:
        read_or_refuse("plan into RAPID (rapid_program)",
                       lambda: rapid_program(plan, "fuzz", robot=cell.robot, workobject=cell.workobject))


def carve_rapid(document):
    """``carve rapid PLAN --out FILE.mod``: a program whole, or no file at all."""
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        source = folder / "plan.json"
        source.write_text(_text(document))
        stderr = io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()), \
                time_limit(TIME_LIMIT_S, "carve rapid"):
            status = main(["rapid", str(source), "--out", str(folder / "out.mod")])
        record("carve rapid", refused=status != 0)
        left = sorted(p.name for p in folder.iterdir() if p != source)
        if status == 0:
            assert left == ["out.mod"], left
        else:
            assert left == [], f"carve rapid failed ({stderr.getvalue().strip()}) but left {left}"
            assert stderr.getvalue().count("\n") == 1 and stderr.getvalue().startswith("carve rapid: ")


def test_mutated_plans_load_or_are_refused():
    run_fuzz(read_plan, 80, document=mutated_plans())


def test_plan_files_load_or_are_refused():
    run_fuzz(load_plan_file, 60, data=plan_files())


def test_mutated_plans_execute_or_are_refused():
    run_fuzz(execute, 50, document=mutated_plans())


def test_mutated_plans_become_rapid_or_are_refused():
    run_fuzz(to_rapid, 20, document=mutated_plans(1))


def test_carve_rapid_writes_whole_or_nothing():
    run_fuzz(carve_rapid, 15, document=mutated_plans(1))


@pytest.mark.slow
def test_plan_readers_more():
    run_fuzz(read_plan, 400, document=mutated_plans())
    run_fuzz(load_plan_file, 300, data=plan_files())
    run_fuzz(execute, 250, document=mutated_plans())
    run_fuzz(to_rapid, 80, document=mutated_plans(1))
    run_fuzz(carve_rapid, 60, document=mutated_plans(1))
