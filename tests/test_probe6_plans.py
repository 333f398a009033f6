"""The sixth outside probe's plans and programs: a pass of 10^30, a string for a boolean, no units, a
29 deg tool-angle jump and a 20 -> 200 mm/s feed jump between frames, a key without its unit suffix,
an integer of 5001 digits, an escape in a designer label, and a LOCAL routine in a RAPID module."""

import json
import subprocess
import sys

import pytest

from planner.cli import main
from planner.errors import PlannerError
from planner.plan import Plan
from robot_model.json_input import load_json
from cli_refusal import refusal
from test_plan_contract_checks import PLAN, changed, frame


@pytest.mark.parametrize("edit, reason", [
    # SILENT 5: a pass is a layer of the board
    (lambda p: p["cuts"][0].update({"pass": 10**30}),
     "pass of cut 'c1' is 1000000000000000000000000000000; it must be an integer in [0, 1000]"),
    (lambda p: p["cuts"][0].update({"pass": 1001}), "pass of cut 'c1' is 1001; it must be an integer in [0, 1000]"),
    # SILENT 6: a boolean, not a word for one
    (lambda p: p.update(simulated_predictions="yes"),
     "simulated_predictions of the plan is 'yes'; it must be true or false"),
    (lambda p: p.update(simulated_predictions=1), "simulated_predictions of the plan is 1; it must be true or false"),
    # SILENT 8: the rake turned 29 deg from one frame to the next (30 -> 59 -> 30)
    (lambda p: frame(2)(p).update(tool_angle_deg=59.0),
     "tool_angle_deg in frame 2 of cut 'c1' is 59.0, 29 deg from frame 1's 30.0; it may change by at most 10 deg "
     "between neighbouring frames"),
    # SILENT 9: 20 -> 200 -> 20 mm/s within 5 mm of travel
    (lambda p: [f.update(feed_mm_s=v) for f, v in zip(p["cuts"][0]["frames"], (20.0, 200.0, 20.0, 20.0))],
     "feed_mm_s in frame 1 of cut 'c1' is 200.0, after frame 0's 20.0 over 5 mm of the cut: the TCP would change "
     "speed at 3960 mm/s^2; a cut's feed may change at most at 1000 mm/s^2 (here: from 0 to 102 mm/s)"),
    (lambda p: [f.update(feed_mm_s=v) for f, v in zip(p["cuts"][0]["frames"], (110.0, 20.0, 20.0, 20.0))],
     "feed_mm_s in frame 1 of cut 'c1' is 20.0, after frame 0's 110.0 over 5 mm"),
    # SILENT 10: a known key without its unit suffix, or in another unit, whatever its spelling ratio
    (lambda p: [f.update(surface=f.pop("surface_mm") + 5.0) for f in p["cuts"][0]["frames"]],
     "frame 0 of cut 'c1' has the key 'surface', which contract 2 does not define there: it is 'surface_mm' "
     "without its unit; give it as 'surface_mm', in mm"),
    (lambda p: frame(1)(p).update(surface_in=0.2),
     "frame 1 of cut 'c1' has the key 'surface_in', which contract 2 does not define there: it is 'surface_mm' in "
     "another unit (in)"),
    (lambda p: frame(0)(p).update(Feed=20.0), "it is 'feed_mm_s' without its unit; give it as 'feed_mm_s', in mm/s"),
    (lambda p: frame(0)(p).update(tool_angle_rad=0.5), "it is 'tool_angle_deg' in another unit (rad)"),
    (lambda p: p["board"].update(thickness_in=2.0), "plan board has the key 'thickness_in'"),
    (lambda p: p["robot"]["workobject"].update(yaw=10.0), "it is 'yaw_deg' without its unit"),
])
def test_a_plan_the_probe_found_accepted_is_refused_in_one_line(edit, reason):
    with pytest.raises(PlannerError) as refused:
        Plan.from_dict(changed(edit))
    assert reason in str(refused.value) and "\n" not in str(refused.value)


def test_what_a_writer_may_add_or_vary_is_still_read():
    # a field of its own beside a known key, and one of another quantity (a speed beside a position)
    plan = Plan.from_dict(changed(lambda p: (frame(0)(p).update(depth_std_mm=0.1, x_mm_s=3.0, depth_mm_min=1.0),
                                             p.update(simulated_predictions=False))))
    assert plan.n_frames == 4 and plan.reading_notes == ()
    # within the limits: passes with gaps up to 1000, a 10 deg turn and a feed change under 1000 mm/s^2
    Plan.from_dict(changed(lambda p: (p["cuts"][0].update({"pass": 1000}), frame(1)(p).update(tool_angle_deg=40.0),
                                      frame(2)(p).update(tool_angle_deg=30.0),
                                      [f.update(feed_mm_s=v) for f, v in zip(p["cuts"][0]["frames"],
                                                                             (20.0, 101.0, 101.0, 20.0))])))


def test_a_plan_without_units_is_read_in_contract_2s_and_the_command_says_so(tmp_path, capsys):
    """SILENT 7: kept (this project's tests and evaluate's sub-plans leave units out, and contract 2 lets
    another tool omit what it does not change), but no longer silently."""
    without = changed(lambda p: p.pop("units"))
    assert Plan.from_dict(without).reading_notes == (
        "the plan states no units; it is read in contract 2's (mm, deg, s, N)",)
    assert Plan.from_dict(PLAN).reading_notes == ()
    path, program = tmp_path / "plan.json", tmp_path / "p.mod"
    path.write_text(json.dumps(without))
    assert main(["rapid", str(path), "--out", str(program)]) == 0
    out = capsys.readouterr().out
    assert "  plan: the plan states no units; it is read in contract 2's (mm, deg, s, N)" in out.splitlines()
    assert main(["check-rapid", str(program), "--plan", str(path)]) == 0
    assert "  plan: the plan states no units" in capsys.readouterr().out


def test_units_that_leave_a_quantity_out_are_read_in_contract_2s_and_say_so():
    """Probe 12 plan_units_missing_force: a units object without force was read without a word."""
    assert Plan.from_dict(changed(lambda p: p["units"].pop("force"))).reading_notes == (
        "the plan's units state no force; read in contract 2's: force (N)",)
    both = changed(lambda p: (p["units"].pop("force"), p["units"].pop("time")))
    assert Plan.from_dict(both).reading_notes == ("the plan's units state no time or force; read in contract 2's: "
                                                  "time (s), force (N)",)


def test_the_tool_angle_jump_is_refused_by_carve_rapid_and_nothing_is_written(tmp_path, capsys):
    path, program = tmp_path / "plan.json", tmp_path / "p.mod"
    path.write_text(json.dumps(changed(lambda p: frame(2)(p).update(tool_angle_deg=59.0))))
    line = refusal(["rapid", path, "--out", program], capsys)
    assert line.startswith("carve rapid: tool_angle_deg in frame 2 of cut 'c1' is 59.0") and not program.exists()


@pytest.mark.parametrize("digits", [1001, 5001])
def test_an_integer_of_too_many_digits_is_refused_in_the_projects_words(tmp_path, capsys, digits):
    """MISLEADING 2: Python's "use sys.set_int_max_str_digits()" advice, now the number's place and size."""
    text = json.dumps(PLAN, indent=1).replace('"version": 1', '"version": 1' + "0" * (digits - 1))
    line = text.splitlines().index(next(l for l in text.splitlines() if '"version"' in l)) + 1
    with pytest.raises(ValueError) as refused:
        load_json(text, "the JSON body", ValueError)
    assert str(refused.value) == (f"the JSON body holds an integer of {digits} digits at line {line}, column 13 "
                                  "(100000000000...); a number may have at most 1000 digits")
    path = tmp_path / "plan.json"
    path.write_text(text)
    message = refusal(["rapid", path, "--out", tmp_path / "p.mod"], capsys)
    assert f"holds an integer of {digits} digits" in message and "sys." not in message
    assert load_json("[" + "9" * 1000 + "]", "x", ValueError) == [int("9" * 1000)]


@pytest.mark.parametrize("argv", [
    ["plan", "--target", "pattern:groove", "--pixel-mm", "4", "--avoid-label", "rough\x1b[2J", "--out", "o.json"],
    ["plan", "--target", "pattern:groove", "--pixel-mm", "4", "--want-label", "crisp\x07", "--out", "o.json"],
    ["train", "--data", "d.csv", "--labels", "rough\x1b]0;T\x07", "--out", "b"],
])
def test_a_designer_label_holding_an_escape_is_refused_at_the_option_shown_escaped(argv, tmp_path):
    """SILENT 15a: the hint repeated the label with its raw ESC; now the option refuses it, escaped."""
    done = subprocess.run([sys.executable, "-m", "planner.cli", *argv], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path)
    assert done.returncode == 2 and "\x1b" not in done.stderr and "\x07" not in done.stderr, done.stderr
    assert "holds the control character (U+00" in done.stderr and "a designer label is a column name" in done.stderr
    assert not any(tmp_path.iterdir())


def test_a_local_routine_or_declaration_passes_check_rapid(tmp_path, capsys):
    """MISLEADING 7: rapidchecker named a valid `LOCAL PROC Cut0001()` as "Bad indentation"."""
    plan, program = tmp_path / "plan.json", tmp_path / "p.mod"
    plan.write_text(json.dumps(PLAN))
    assert main(["rapid", str(plan), "--out", str(program)]) == 0
    text = program.read_text()
    assert "\n  PROC Cut" in text
    local = text.replace("\n  PROC Cut", "\n  LOCAL PROC Cut").replace("\n  CONST robtarget", "\n  LOCAL CONST robtarget")
    program.write_text(local)
    capsys.readouterr()
    assert main(["check-rapid", str(program), "--plan", str(plan)]) == 0, capsys.readouterr().err
    capsys.readouterr()
    # what rapidchecker still refuses is named as before: a routine indented wrongly
    program.write_text(local.replace("\n  LOCAL PROC Cut", "\n   LOCAL PROC Cut", 1))
    assert "Bad indentation" in refusal(["check-rapid", program], capsys)
