"""Probe 14's datasets in another unit or beyond their tool, taken without a word (issue 14, S1): every feed in
mm/min, every depth in metres with material removed, a commanded depth far past the gouge's radius."""

import numpy as np
import pytest

from dataset_edits import changed, human_columns, written

from cli_refusal import refusal
from nets.dataset_extras import COMMAND_PAST_RADIUS_MM
from nets.dataset_units import METRES_BELOW, MIN_REMOVED_FRAMES, MM_PER_MIN_ABOVE
from nets.errors import DatasetError
from nets.workshop.sessions import WideRange, record_session
from nets.workshop.workshop import Workshop
from robot_model.gouge import Gouge


@pytest.fixture(scope="module")
def human():
    """The probe's base.csv: three human cuts of the default gouge (gouge-9-20, radius 10 mm)."""
    return human_columns()


def test_every_feed_in_mm_per_min_is_refused_naming_the_unit(human, tmp_path, capsys):
    # feed_mm_min.csv: every feed 900, within the per-frame [0.1, 7000] mm/s
    path = written(human, tmp_path / "feed_mm_min.csv", "feed_mm_s", ["900"] * len(human["feed_mm_s"]))
    assert refusal(["dataset", path], capsys) == (
        f"carve dataset: every feed_mm_s of {path} is over 120 (at least 900); no session of the workshop cuts faster "
        "than 60 mm/s: are they mm/min? give mm/s")
    with pytest.raises(DatasetError, match="at least [0-9.]+\\); no session of the workshop"):
        changed(human, feed_mm_s=human["feed_mm_s"] * 60.0)
    fast = np.full(len(human["cut_id"]), MM_PER_MIN_ABOVE + 1.0)
    with pytest.raises(DatasetError, match="are they mm/min"):
        changed(human, feed_mm_s=fast)
    fast[7] = MM_PER_MIN_ABOVE   # a file with one feed at the bound is no file in mm/min
    changed(human, feed_mm_s=fast)


def test_the_feed_bound_is_twice_the_workshops_fastest_feed():
    assert MM_PER_MIN_ABOVE == 2 * WideRange().feed_mm_s[1]


def test_depths_in_metres_with_material_removed_are_refused(human):
    # depth_m.csv: every depth 0.0007 mm, every frame labelled material_removal 1, widths of 5-18 mm
    with pytest.raises(DatasetError, match=r"^every depth_mm of <memory> is under 0.01 \(at most 0.0007\), yet 60 frames "
                                           r"are labelled material_removal 1, a groove at least 0.2 mm deep: are they "
                                           r"metres\? give millimetres$"):
        changed(human, depth_mm=np.full(len(human["cut_id"]), 0.0007))


def test_a_few_shallow_frames_labelled_removed_are_scan_noise_not_metres(human):
    n = len(human["cut_id"])
    removal = np.zeros(n, dtype=np.int8)
    removal[:MIN_REMOVED_FRAMES - 1] = 1
    shallow = np.full(n, METRES_BELOW / 2)
    changed(human, depth_mm=shallow, material_removal=removal, tool_damaging=np.zeros(n, dtype=np.int8))
    removal[MIN_REMOVED_FRAMES - 1] = 1
    with pytest.raises(DatasetError, match=f"yet {MIN_REMOVED_FRAMES} frames are labelled material_removal 1"):
        changed(human, depth_mm=shallow, material_removal=removal, tool_damaging=np.zeros(n, dtype=np.int8))


def test_a_commanded_depth_far_past_the_gouges_radius_is_refused_naming_row_and_bound(human):
    # tdepth_50.csv: row 6 commands 50 mm on a gouge-9-20 (radius 10 mm)
    command = human["target_depth_mm"].copy()
    command[5] = 50.0
    with pytest.raises(DatasetError, match=r"^target_depth_mm in row 6 of <memory> is 50.0, deeper than tool 'gouge-9-20' is driven: "
                                           r"it must be <= 22 mm, the tool's radius \(10 mm"):
        changed(human, target_depth_mm=command)
    command[5] = 10.0 + COMMAND_PAST_RADIUS_MM
    changed(human, target_depth_mm=command)


def test_the_workshops_deepest_stall_cuts_on_a_narrow_gouge_are_kept():
    # the robot-only session drives a 3 mm gouge (radius 1.5 mm) up to 6 mm deep: 4 radii, within the rule
    data = record_session("robot-only", Workshop(seed=0, gouge=Gouge.sweep9(3.0)), n_cuts=40, seed=0)
    assert np.max(data["target_depth_mm"]) > 3.9 * 1.5
    assert WideRange().target_depth_mm[1] * 2 == COMMAND_PAST_RADIUS_MM
