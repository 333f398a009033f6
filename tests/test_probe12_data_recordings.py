"""Recording inputs of the twelfth outside probe that ``carve import-recording`` accepted silently or
refused for the wrong reason (issue 14).

Each case is the shipped sample recording (tests/fixtures/recording, written by
nets.recordings.sample_recording) with one thing changed as the probe changed it; the refusal is
one line naming the file, the value and the rule. The sample itself still imports unchanged
(tests/test_recordings_cli.py).
"""

from pathlib import Path

import pytest

from nets.recordings.mocap import read_mocap
from nets.recordings.plain_mocap import write_plain_mocap
from test_probe11_recordings import refused, replaced, rows_of, write_rows
from planner.cli import main
from test_recordings_cli import SAMPLE, sample_arguments


def test_fiducials_whose_scan_places_alone_are_in_metres_are_named_so(tmp_path, capsys):
    """The scan in mm, its fiducials file's scan places in metres: it said 'give it (--scan-units m)', which would
    rescale the mesh too (and before that, that the fiducials lie on one line)."""
    rows = rows_of(SAMPLE / "fiducials.csv")
    for row in rows[1:]:
        row[4:7] = [f"{float(cell) / 1000:.7f}" for cell in row[4:7]]
    fiducials = write_rows(tmp_path / "fiducials.csv", rows)
    line = refused(tmp_path, capsys, replaced(sample_arguments(), "--fiducials", fiducials))
    assert line.startswith(f"carve import-recording: scan {SAMPLE / 'scan.ply'}: its 8 fiducials spread 0.066")
    assert line.endswith(" mm (RMS about their centre) in the scan read in mm, but 66.1 mm on the board (0.001 times), "
                         "yet the mesh read in mm is 195.2 mm across, as the 140 x 90 mm board is (166.4 mm): the "
                         "fiducials' scan places (x_scan, y_scan, z_scan) look like m, not the scan's mm; write them in "
                         "the scan's unit")
    assert "--scan-units" not in line


def test_a_scan_in_mm_given_as_metres_names_mm(tmp_path, capsys):
    """Probe 12's rec_scan_units_m (open since probe 11): fixed by 4354add, held here with its fiducials in mm."""
    line = refused(tmp_path, capsys, [*sample_arguments(), "--scan-units", "m"])
    assert line.endswith("so the scan reads 1001 times the board's size: its unit looks like mm, not m (in mm it reads "
                         "1 times); give it (--scan-units mm)")


def with_board(arguments: list, length, width) -> list:
    arguments = list(arguments)
    arguments[arguments.index("--board-length-mm") + 1] = length
    arguments[arguments.index("--board-width-mm") + 1] = width
    return arguments


@pytest.mark.parametrize("scan", [False, True])
def test_a_board_size_in_metres_is_named_so(tmp_path, capsys, scan):
    """0.14 x 0.09 (metres) without --scan imported cuts at x = 112 mm; with it, was blamed on the scan's pixels."""
    line = refused(tmp_path, capsys, with_board(sample_arguments(scan=scan), 0.14, 0.09))
    assert line == ("carve import-recording: board_length_mm (--board-length-mm) is 0.14 mm; a board must be >= 1 mm "
                    "along each side, the narrowest gouge's width: is it in metres (0.14 m is 140 mm)?")


def test_cuts_off_the_board_are_refused_naming_the_cut_and_frame(tmp_path, capsys):
    line = refused(tmp_path, capsys, with_board(sample_arguments(scan=False), 2, 90))
    assert line == (f"carve import-recording: cut take-001 of {SAMPLE / 'take.csv'} has frame 0 at x_mm 112.7 (time_s "
                    "1.182 s) (and 19 more of its frames), off the 2 x 90 mm board: a cut's frames lie in [-50, 52] mm "
                    "(board_length_mm 2 + 50, half the widest gouge, beyond the edge); check --board-length-mm (is it "
                    "in metres? 2 m is 2000 mm, which holds the cut) and the board frame (--board-axes, "
                    "--board-origin-mm)")
    line = refused(tmp_path, capsys, with_board(sample_arguments(scan=False), 140, 2))
    assert "off the 140 x 2 mm board: a cut's frames lie in [-50, 52] mm (board_width_mm 2 + 50" in line
    line = refused(tmp_path, capsys, with_board(sample_arguments(scan=False), 40, 90))
    assert "off the 40 x 90 mm board" in line and "is it in metres" not in line   # 40 m is past any board


def test_a_gap_in_the_force_log_under_a_cut_is_refused_naming_it(tmp_path, capsys):
    """2 s of the log cut out under take-001: its frames read a smooth ramp interpolated across the hole."""
    rows = rows_of(SAMPLE / "force.csv")
    force = write_rows(tmp_path / "force.csv", rows[:800] + rows[1600:])
    line = refused(tmp_path, capsys, replaced(sample_arguments(), "--force", force))
    assert line == (f"carve import-recording: force log {force} has no sample from 1.488 s to 3.491 s on the "
                    "motion-capture clock, a gap of 2 s under frame 3 of cut take-001 at 1.566 s (and 16 more of its "
                    "frames); a frame's force is the mean over 25 ms about it, so a gap longer than that under a cut "
                    "would be interpolated across: the log must record every cut without a break")


def test_a_gap_in_the_force_log_between_cuts_is_let_be(tmp_path, capsys):
    """A 2.2 s hole where the tool is in the air (between take-001, ending at 3.4 s, and take-002 at 7.2 s on the
    motion-capture clock) holds no frame's force."""
    rows = rows_of(SAMPLE / "force.csv")
    force = write_rows(tmp_path / "force.csv", rows[:1820] + rows[2700:])
    assert main(["import-recording", *map(str, replaced(sample_arguments(), "--force", force)),
                 "--out", str(tmp_path / "rows.csv")]) == 0
    assert "wrote 3 recorded cuts" in capsys.readouterr().out


# ---- the plain layout ------------------------------------------------------------------------------

def plain_take(tmp_path, position_scale=1.0, time_scale=1.0) -> Path:
    """The sample's take in the plain layout, its positions and times scaled (0.001: metres written as mm)."""
    take = read_mocap(SAMPLE / "take.csv")
    bodies = {name: (track.position_mm * position_scale, track.quaternion_xyzw) for name, track in take.bodies.items()}
    return write_plain_mocap(tmp_path / "plain.csv", take.time_s * time_scale, bodies)


def test_the_sample_in_the_plain_layout_imports(tmp_path, capsys):
    arguments = replaced(sample_arguments(scan=False), None, plain_take(tmp_path))
    assert main(["import-recording", *map(str, arguments), "--out", str(tmp_path / "rows.csv")]) == 0
    assert "wrote 3 recorded cuts (42 frames)" in capsys.readouterr().out


def test_a_plain_row_with_a_position_but_no_orientation_is_refused_naming_it(tmp_path, capsys):
    """It was dropped as a body not seen, its position discarded without a word."""
    rows = rows_of(plain_take(tmp_path))
    rows[21][5:9] = [""] * 4
    take = write_rows(tmp_path / "partial.csv", rows)
    line = refused(tmp_path, capsys, replaced(sample_arguments(scan=False), None, take))
    assert line == (f"carve import-recording: line 22 of {take} gives body 'Gouge' x_mm, y_mm, z_mm but leaves qw, qx, "
                    "qy, qz empty (column 6); a body's pose is all seven cells, or none where the body was not seen")


def test_a_plain_take_timed_in_milliseconds_is_told_so(tmp_path, capsys):
    """It was refused in one very long line of cut fragments, tracking gaps and short touches."""
    take = plain_take(tmp_path, time_scale=1000.0)
    line = refused(tmp_path, capsys, replaced(sample_arguments(scan=False), None, take))
    assert line == (f"carve import-recording: {take} is sampled at 0.1 Hz (10 s apart); tracking a stroke needs at "
                    "least 25 Hz (five samples in the tip's 0.2 s smoothing window); read as milliseconds it is 100 Hz "
                    "over 14.53 s, so its time looks like milliseconds: write it in seconds")


def test_a_take_too_slow_for_the_smoothing_is_refused_naming_the_rate(tmp_path, capsys):
    take = plain_take(tmp_path, time_scale=5.0)   # 20 Hz: no unit, but too slow to track a stroke
    line = refused(tmp_path, capsys, replaced(sample_arguments(scan=False), None, take))
    assert line == (f"carve import-recording: {take} is sampled at 20 Hz (0.05 s apart); tracking a stroke needs at "
                    "least 25 Hz (five samples in the tip's 0.2 s smoothing window)")


@pytest.mark.parametrize("unit, scale, moved, per_unit", [("metres", 0.001, "0.192", "1000"),
                                                          ("centimetres", 0.1, "19.2", "10")])
def test_a_plain_take_in_metres_or_centimetres_names_the_unit(tmp_path, capsys, unit, scale, moved, per_unit):
    """It was blamed on the board frame, the tip and the body names, as no cut found."""
    take = plain_take(tmp_path, position_scale=scale)
    line = refused(tmp_path, capsys, replaced(sample_arguments(scan=False), None, take))
    assert line == (f"carve import-recording: no cut found in {take} as millimetres: the tool's rigid body ('Gouge') "
                    f"moves {moved} mm in all (its bounding box's diagonal) and the tip never goes more than 0.3 mm "
                    f"below the board's surface for 5 mm; read as {unit} (x {per_unit}) it holds 3 cuts, so its "
                    f"positions look like {unit}: the plain layout's x_mm, y_mm, z_mm are millimetres, write them so")


def test_a_plain_take_with_no_cut_in_any_unit_still_names_the_board_frame(tmp_path, capsys):
    arguments = replaced(sample_arguments(scan=False), None, plain_take(tmp_path))
    arguments[arguments.index("--board-origin-mm") + 1:arguments.index("--board-origin-mm") + 4] = [-70, 200, 45]
    line = refused(tmp_path, capsys, arguments)
    assert "no cut found in" in line and "check the board frame (its axes and origin)" in line
    assert "look like" not in line
