"""Probe 12's silent accepts and misleading lines at the command line, the API and the service (issue 14)."""

import numpy as np
import pytest
from PIL import Image

from cli_refusal import refusal
from planner.api import plan_target
from planner.errors import PlannerError
from targets.board import Board
from targets.errors import TargetError
from targets.heightfield import Heightfield
from targets.io import load_target
from targets.patterns import pattern

NOTHING = "is nowhere deeper than 0.1 mm (its deepest point is {} mm): no pixel is deep enough to carve, by the region tolerance (targets/metrics.py)"


def test_carve_plan_refuses_a_npy_in_metres_naming_its_deepest_point_and_the_metres(tmp_path, capsys):
    # probe 12 tg_plan_npy_metres: a 0-cut plan written, exit 0
    path = tmp_path / "metres.npy"
    np.save(path, pattern("waves", pixel_mm=4.0).depth_mm / 1000.0)
    deepest = float(np.load(path).max())
    out = tmp_path / "plan.json"
    line = refusal(["plan", "--target", path, "--pixel-mm", "4", "--planner", "boolean", "--out", out], capsys)
    assert line == (f"carve plan: {path} " + NOTHING.format(f"{deepest:.3g}") + "; if its depths are in metres, give "
                    f"them in mm: its deepest point would be {deepest * 1000:.3g} mm")
    assert not out.exists()


def test_carve_plan_refuses_an_all_zero_npy_before_the_bundle_is_read(tmp_path, capsys):
    # probe 12 tg_plan_npy_zero_learned: the learned planner wrote a 0-cut plan; no metres hint for a flat target
    path = tmp_path / "zero.npy"
    np.save(path, np.zeros((20, 30)))
    line = refusal(["plan", "--target", path, "--pixel-mm", "4", "--models", tmp_path / "no-bundle", "--out",
                    tmp_path / "plan.json"], capsys)
    assert line == f"carve plan: {path} " + NOTHING.format("0")


def test_plan_target_refuses_a_flat_heightfield_before_planning():
    # probe 12 api_pt_flat_hf
    with pytest.raises(PlannerError) as refused:
        plan_target(Heightfield.flat(Board(60, 40, 40), 2.0), planner="boolean", robot=None)
    assert str(refused.value) == "the target " + NOTHING.format("0")


def _grey_png(path):
    Image.fromarray(np.tile(np.linspace(0, 255, 30).astype(np.uint8), (20, 1))).save(path)
    return path


@pytest.mark.parametrize("command", ["target", "plan"])
def test_a_png_read_shallower_than_the_region_tolerance_is_refused(tmp_path, capsys, command):
    # probe 12 tg_png_depth_m (carve target) and tg_plan_png_depth_m: --depth-mm 0.004, a depth in metres
    png = _grey_png(tmp_path / "relief.png")
    out = tmp_path / ("t.npy" if command == "target" else "plan.json")
    argv = [command, png] if command == "target" else [command, "--target", png, "--planner", "boolean"]
    line = refusal(argv + ["--pixel-mm", "2", "--depth-mm", "0.004", "--out", out], capsys)
    assert line == (f"carve {command}: full-scale depth (--depth-mm) is 0.004 mm; it must be more than 0.1 mm, the "
                    "depth below which a pixel is not part of the target (targets.metrics.REGION_TOLERANCE_MM): a "
                    "shallower PNG carves nothing")
    assert not out.exists()
    assert load_target(png, pixel_mm=2.0, depth_mm=0.11).max_depth_mm == pytest.approx(0.11)   # just over it: read


def test_a_png_whose_text_field_is_shallower_than_the_region_tolerance_is_refused_naming_the_field(tmp_path):
    from PIL import PngImagePlugin

    info = PngImagePlugin.PngInfo()
    info.add_text("adaptive-carving:full_scale_depth_mm", "0.05")
    path = tmp_path / "shallow.png"
    Image.fromarray(np.zeros((10, 10), np.uint8)).save(path, pnginfo=info)
    with pytest.raises(TargetError, match=r"^full-scale depth \(text field adaptive-carving:full_scale_depth_mm of "
                                          r".*shallow.png\) is 0.05 mm; it must be more than 0.1 mm"):
        load_target(path, pixel_mm=2.0)


def test_a_pattern_listed_twice_in_patterns_txt_is_refused_naming_both_lines(tmp_path):
    # probe 12 batch_patterns_dup: planned once, without a word about the second line
    from planner.batch import find_targets

    (tmp_path / "patterns.txt").write_text("pattern:waves\n# a comment\npattern:flutes\n  pattern:waves \n")
    with pytest.raises(PlannerError) as refused:
        find_targets(tmp_path)
    assert str(refused.value) == (f"line 4 of {tmp_path / 'patterns.txt'} is 'pattern:waves', as line 1 is; list each "
                                  "pattern once")
    (tmp_path / "patterns.txt").write_text("pattern:waves\n\npattern:flutes\n")
    assert [target.name for target in find_targets(tmp_path)] == ["pattern_waves", "pattern_flutes"]


@pytest.mark.parametrize("host, port", [("127.0.0.1:8000", "8000"), ("0.0.0.0:80", "80"), ("[::1]:8080", "8080")])
def test_carve_serve_names_a_port_glued_to_the_host(capsys, host, port):
    # probe 12 serve_host_with_port: said to serve beyond this machine, and sent to make a key
    line = refusal(["serve", "--host", host], capsys)
    assert line == f"carve serve: --host {host} holds a port ({port}); give the address alone and the port as --port {port}"


def test_a_closed_standard_output_ends_the_command_quietly(tmp_path):
    # probe 12 misc_eval_target_other_pattern: `carve evaluate ... | head` ended 'cannot use: Broken pipe', exit 1
    import os
    import subprocess
    import sys

    read, write = os.pipe()
    os.close(read)   # the reader gone before the command writes its line, as head's after its bytes
    out = tmp_path / "flutes.npy"
    done = subprocess.run([sys.executable, "-m", "planner.cli", "target", "pattern:flutes", "--pixel-mm", "4",
                           "--out", str(out)], stdout=write, stderr=subprocess.PIPE, text=True, timeout=120)
    os.close(write)
    assert (done.returncode, done.stderr) == (141, "")   # 128 + SIGPIPE, as a shell reports such a tool
    assert out.exists()   # the work was done; only its line found no reader
