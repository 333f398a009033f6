"""Recording inputs of the eleventh outside probe that ``carve import-recording`` accepted silently or
refused for the wrong reason (issue 14).

Each case is the shipped sample recording (tests/fixtures/recording, written by
nets.recordings.sample_recording) with one thing changed as the probe changed it; the refusal is
one line naming the file, the value and the rule. The sample itself still imports unchanged
(tests/test_recordings_cli.py).
"""

from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from cli_refusal import refusal
from nets.errors import RecordingError, ScanError
from nets.recordings.clock import ClockAlignment
from nets.recordings.force_checks import check_tared
from nets.recordings.force_log import ForceLog
from nets.recordings.pivot import calibrate_pivot
from nets.recordings.scan_register import fit_fiducials
from nets.recordings.tip_track import TipTrack
from nets.recordings.tracks import LengthUnits, PoseTrack
from planner.cli import main
from test_probe4_recordings import rows_of, write_rows
from test_recordings_cli import SAMPLE, TRUTH, sample_arguments


def replaced(arguments: list, flag: str, path) -> list:
    """``arguments`` with the file after ``flag`` (or the take, for ``flag`` None) replaced by ``path``."""
    arguments = list(arguments)
    arguments[0 if flag is None else arguments.index(flag) + 1] = path
    return arguments


def refused(tmp_path, capsys, arguments) -> str:
    """The one line ``carve import-recording`` refuses ``arguments`` with; it writes no rows."""
    line = refusal(["import-recording", *arguments, "--out", tmp_path / "rows.csv"], capsys)
    assert not (tmp_path / "rows.csv").exists()
    return line


# ---- fiducials -------------------------------------------------------------------------------------

def test_a_fiducial_listed_twice_is_refused_naming_it_and_both_lines(tmp_path, capsys):
    rows = rows_of(SAMPLE / "fiducials.csv")
    fiducials = write_rows(tmp_path / "fiducials.csv", rows + [rows[1]])
    assert refused(tmp_path, capsys, replaced(sample_arguments(), "--fiducials", fiducials)) == (
        f"carve import-recording: fiducials file {fiducials} names 'f1' twice, in lines 2 and {len(rows) + 1}; each "
        "fiducial must be listed once, under a name of its own")


# ---- the force log ---------------------------------------------------------------------------------

def force_log(tmp_path, change) -> Path:
    """The sample's force log (400 Hz, N) with ``change`` applied to its rows of cells (after the header)."""
    header, *rows = rows_of(SAMPLE / "force.csv")
    return write_rows(tmp_path / "force.csv", [header] + change(rows))


def with_force(tmp_path, change, *extra) -> list:
    return replaced(sample_arguments(scan=False), "--force", force_log(tmp_path, change)) + list(extra)


@pytest.mark.parametrize("offset", [(), ("--clock-offset-s", TRUTH["clock_offset_s"])])
def test_a_dead_sensors_flat_log_is_refused_with_or_without_the_clock_offset(tmp_path, capsys, offset):
    """Given the offset, the all-zero log was imported: 0 N on frames 3 mm deep, the stall lost."""
    arguments = with_force(tmp_path, lambda rows: [[row[0], "0", "0", "0"] for row in rows], *offset)
    assert refused(tmp_path, capsys, arguments) == (
        f"carve import-recording: the force in force log {tmp_path / 'force.csv'} is 0 N at every one of its 6214 "
        "samples (flat); a log of cuts changes as the edge goes in and out of the wood: check that the sensor is "
        "plugged in and logging")


def test_a_log_too_sparse_for_the_force_window_is_refused_naming_both_rates(tmp_path, capsys):
    """Every 40th sample of 400 Hz: the 25 ms window held at most one, and peak and stall were lost."""
    arguments = with_force(tmp_path, lambda rows: rows[::40])
    assert refused(tmp_path, capsys, arguments) == (
        f"carve import-recording: force log {tmp_path / 'force.csv'} is sampled at 10 Hz (0.1 s apart, median); each "
        "frame's force is the mean over 25 ms, which must hold 2 samples or more: log at least 80 Hz")


def test_a_log_timed_in_milliseconds_is_told_so(tmp_path, capsys):
    """time_s in ms: 400 Hz read as 0.4 Hz, spanning a thousand times the take."""
    arguments = with_force(tmp_path, lambda rows: [[f"{float(row[0]) * 1000:.1f}"] + row[1:] for row in rows])
    line = refused(tmp_path, capsys, arguments)
    assert line.startswith(f"carve import-recording: force log {tmp_path / 'force.csv'} is sampled at 0.4 Hz (2.5 s "
                           "apart, median); each frame's force is the mean over 25 ms, which must hold 2 samples or "
                           "more: log at least 80 Hz; but it spans 15532 s, 1069")
    assert line.endswith(" times the take's 14.53 s, so its time_s looks like milliseconds (400 Hz): write its time in "
                         "seconds")


def test_a_log_at_the_least_rate_still_imports(tmp_path, capsys):
    """Every 5th sample of 400 Hz is 80 Hz: two samples in every 25 ms window."""
    arguments = with_force(tmp_path, lambda rows: rows[::5])
    assert main(["import-recording", *map(str, arguments), "--out", str(tmp_path / "rows.csv")]) == 0
    assert "wrote 3 recorded cuts" in capsys.readouterr().out


def test_a_log_in_kilonewtons_is_refused_naming_the_unit(tmp_path, capsys):
    """The probe's log: every component divided by 1000, 0.03-0.22 'N' on frames cutting 3 mm deep."""
    def kilonewtons(rows):
        return [[row[0]] + [f"{float(cell) / 1000:.6f}" for cell in row[1:4]] for row in rows]
    line = refused(tmp_path, capsys, with_force(tmp_path, kilonewtons))
    assert line.startswith(f"carve import-recording: force log {tmp_path / 'force.csv'} reads at most 0.22")
    assert line.endswith("mm); a cut that deep takes at least 1 N: is the log in kN under its fx_n, fy_n, fz_n headers "
                         "(a thousandth of the newtons)? log the force in newtons")


def test_an_untared_log_is_refused_with_its_median_in_the_air(tmp_path, capsys):
    """The probe's log: +100 N on fz throughout, so every frame's force 100 N too high."""
    line = refused(tmp_path, capsys, with_force(tmp_path, lambda rows: [
        row[:3] + [f"{float(row[3]) + 100:.3f}"] for row in rows]))
    start, rest = line.split(" N while the tool is in the air (the take's ")
    assert start.startswith(f"carve import-recording: force log {tmp_path / 'force.csv'} reads a median ")
    assert float(start.rsplit(" ", 1)[1]) == pytest.approx(100.0, abs=1.0)
    assert " samples with the tip more than 2 mm above the board), and at least " in rest
    assert rest.endswith(" N at 95 % of its samples; a tared log reads at most 10 N in the air: tare the sensor (zero "
                         "it with the tool held still out of the wood) and log again")


def test_a_log_near_zero_but_not_in_the_air_names_the_clock_offset():
    """A tared log on the wrong clock reads the cuts' force where the tool is in the air."""
    t = np.arange(0.0, 10.0, 0.01)
    depth = np.where(t < 2.0, -5.0, 2.0)                  # in the air for 2 s, then in the wood
    tip = TipTrack(t, np.column_stack([t, 0 * t, -depth]), np.tile([0.0, 0.0, 1.0], (t.size, 1)), np.ones(t.size))
    log = ForceLog(t, np.where(t < 8.0, 60.0, 0.5), "force.csv")   # shifted 8 s: its quiet end under the air
    with pytest.raises(RecordingError) as caught:
        check_tared(log, tip, ClockAlignment(-6.0))
    assert str(caught.value) == (
        "force log force.csv reads a median 60 N while the tool is in the air (the take's 200 samples with the tip "
        "more than 2 mm above the board), though it reads 0.5 N or less at 5 % of its samples; a tared log reads at "
        "most 10 N in the air, so the clock offset (-6.0000 s, as given) lines the cuts' force up with the tool in "
        "the air: check the offset (clock_offset_s)")


# ---- the motion capture ----------------------------------------------------------------------------

def test_a_take_with_the_tool_and_board_names_swapped_says_so(tmp_path, capsys):
    """It blamed the clamp: 'the board moved by 103 mm ... clamp the board while carving'."""
    rows = rows_of(SAMPLE / "take.csv")
    tool, board = TRUTH["bodies"]["tool"], TRUTH["bodies"]["board"]
    rows[3] = [{tool: board, board: tool}.get(cell, cell) for cell in rows[3]]   # line 4: the Name line
    take = write_rows(tmp_path / "take.csv", rows, "\r\n")
    line = refused(tmp_path, capsys, replaced(sample_arguments(scan=False), None, take))
    assert line.startswith(f"carve import-recording: the board ({board!r}) moved by 103 mm from its mean pose at "
                           f"sample 32 of {take}, while the tool ({tool!r}) stayed within 0.")
    assert line.endswith(f" deg of its own; a clamped board stays put and a tool in the hand moves, so the two rigid "
                         f"bodies look swapped: give the tool's as tool_body (--tool-body {board}) and the board's as "
                         f"board_body (--board-body {tool})")


def test_a_board_that_moved_beside_a_moving_tool_still_blames_the_clamp(tmp_path, capsys):
    """The board's body drifting 5 mm over the take (the probe's board_drifts_5mm)."""
    rows = rows_of(SAMPLE / "take.csv")
    first = 7
    n = len(rows) - first
    for k, row in enumerate(rows[first:]):
        if row[14]:   # the board's Position Y
            row[14] = f"{float(row[14]) + 5.0 * k / n:.4f}"
    take = write_rows(tmp_path / "take.csv", rows, "\r\n")
    line = refused(tmp_path, capsys, replaced(sample_arguments(scan=False), None, take))
    assert line.startswith(f"carve import-recording: the board ({TRUTH['bodies']['board']!r}) moved by 2.")
    assert line.endswith("; it must stay within 2 mm: clamp the board while carving")


def test_a_pivot_recording_of_millimetres_marked_centimeters_names_the_unit(tmp_path, capsys):
    """It blamed the edge: 'RMS residual of 8.21 mm ... hold the edge still in its divot'."""
    rows = rows_of(SAMPLE / "pivot.csv")
    rows[0] = ["Centimeters" if cell == "Millimeters" else cell for cell in rows[0]]
    pivot = write_rows(tmp_path / "pivot.csv", rows, "\r\n")
    assert refused(tmp_path, capsys, replaced(sample_arguments(scan=False), "--pivot", pivot)) == (
        f"carve import-recording: the pivot calibration from {pivot} puts the tip 1850 mm from the tool body's origin "
        f"(RMS residual 8.21 mm); a carving tool's edge lies at most 600 mm from the markers on its handle: {pivot} "
        "states Length Units Centimeters, and read as millimetres the tip is 185 mm away with a residual of 0.821 mm, "
        "so its positions look like millimetres marked Centimeters: export it again with the Length Units it was "
        "captured in (e.g. Millimeters)")


def test_a_tip_too_far_for_any_carving_tool_is_refused_in_millimetres_too():
    turns = Rotation.from_rotvec(np.deg2rad(30) * np.random.default_rng(0).uniform(-1, 1, (50, 3)))
    tip, pivot = np.array([0.0, 0.0, -800.0]), np.array([500.0, 20.0, 100.0])
    track = PoseTrack("Gouge", pivot - turns.apply(tip), turns.as_quat())
    with pytest.raises(RecordingError) as caught:
        calibrate_pivot(track, source="pivot.csv", length_units=LengthUnits("Millimeters", 1.0))
    assert str(caught.value) == (
        "the pivot calibration from pivot.csv puts the tip 800 mm from the tool body's origin (RMS residual 0.00 "
        "mm); a carving tool's edge lies at most 600 mm from the markers on its handle: hold the edge still in its "
        "divot while swinging the handle about it")


def test_a_take_of_millimetres_marked_centimeters_names_the_unit(tmp_path, capsys):
    """It blamed the board: 'the board moved by 3.58 mm ... clamp the board while carving' (its noise, ten times)."""
    rows = rows_of(SAMPLE / "take.csv")
    rows[0] = ["Centimeters" if cell == "Millimeters" else cell for cell in rows[0]]
    take = write_rows(tmp_path / "take.csv", rows, "\r\n")
    line = refused(tmp_path, capsys, replaced(sample_arguments(scan=False), None, take))
    assert line.startswith(f"carve import-recording: the tool's rigid body ('Gouge') comes no nearer than 1721 mm to "
                           f"the board's ('Board') in {take}, but a tip 185 mm from it cuts the 140 x 90 mm board only "
                           "within ")
    assert line.endswith(f" mm: {take} states Length Units Centimeters, and read as millimetres the nearest is 172.1 mm, "
                         "so its positions look like millimetres marked Centimeters: export it again with the Length "
                         "Units it was captured in (e.g. Millimeters)")


def test_a_take_in_metres_marked_meters_still_imports(tmp_path, capsys):
    """The check reads the take as stated: every position in metres, marked so, is the sample again."""
    rows = rows_of(SAMPLE / "take.csv")
    rows[0] = ["Meters" if cell == "Millimeters" else cell for cell in rows[0]]
    for row in rows[7:]:
        for j in (6, 7, 8, 13, 14, 15):   # Position X, Y, Z of the tool and the board
            row[j] = f"{float(row[j]) / 1000:.7f}" if row[j] else ""
    take = write_rows(tmp_path / "take.csv", rows, "\r\n")
    arguments = replaced(sample_arguments(scan=False), None, take)
    assert main(["import-recording", *map(str, arguments), "--out", str(tmp_path / "rows.csv")]) == 0
    assert "wrote 3 recorded cuts" in capsys.readouterr().out


# ---- the scan --------------------------------------------------------------------------------------

def scaled_scan(tmp_path, factor: float) -> Path:
    """The sample's scan with every vertex times ``factor`` (0.001: metres written where mm are read)."""
    mesh = trimesh.load(SAMPLE / "scan.ply", process=False)
    mesh.vertices = np.asarray(mesh.vertices) * factor
    path = tmp_path / "scan.ply"
    mesh.export(path)
    return path


def test_a_scan_and_fiducials_in_metres_read_as_mm_name_the_unit(tmp_path, capsys):
    """It said 'the 8 fiducials_scan_mm lie 0.0347 mm (RMS) from one line': a field's name, and the wrong cause."""
    rows = rows_of(SAMPLE / "fiducials.csv")
    for row in rows[1:]:
        row[4:7] = [f"{float(cell) / 1000:.7f}" for cell in row[4:7]]
    fiducials = write_rows(tmp_path / "fiducials.csv", rows)
    scan = scaled_scan(tmp_path, 0.001)
    arguments = replaced(replaced(sample_arguments(), "--scan", scan), "--fiducials", fiducials)
    line = refused(tmp_path, capsys, arguments)
    assert line.startswith(f"carve import-recording: scan {scan}: its 8 fiducials spread 0.066")
    assert line.endswith(" mm (RMS about their centre) in the scan read in mm, but 66.1 mm on the board, so the scan "
                         "reads 0.001 times the board's size: its unit looks like m, not mm (in m it reads 1 times); "
                         "give it (--scan-units m)")
    assert "fiducials_scan_mm" not in line


def test_a_scan_in_metres_without_fiducials_names_the_unit(tmp_path, capsys):
    scan = scaled_scan(tmp_path, 0.001)
    arguments = replaced(sample_arguments(), "--scan", scan)
    del arguments[arguments.index("--fiducials"):arguments.index("--fiducials") + 2]
    line = refused(tmp_path, capsys, arguments)
    assert line.startswith(f"carve import-recording: scan {scan}: it is 0.1")
    assert line.endswith(" mm across (its bounding box's diagonal) read in mm, but the 140 x 90 mm board is 166.4 mm "
                         "across, so the scan reads 0.00117 times the board's size: its unit looks like m, not mm (in m "
                         "it reads 1.17 times); give it (--scan-units m)")


def test_a_scan_in_metres_given_as_metres_still_imports(tmp_path, capsys):
    rows = rows_of(SAMPLE / "fiducials.csv")
    for row in rows[1:]:
        row[4:7] = [f"{float(cell) / 1000:.7f}" for cell in row[4:7]]
    fiducials = write_rows(tmp_path / "fiducials.csv", rows)
    arguments = replaced(replaced(sample_arguments(), "--scan", scaled_scan(tmp_path, 0.001)), "--fiducials", fiducials)
    assert main(["import-recording", *map(str, arguments), "--scan-units", "m", "--out", str(tmp_path / "rows.csv")]) == 0
    assert "wrote 3 recorded cuts" in capsys.readouterr().out


def test_fiducials_on_a_line_are_named_without_a_field_name():
    board = [[0, 0, 0], [50, 0, 0], [0, 40, 0]]
    with pytest.raises(ScanError) as caught:
        fit_fiducials(board, [[0, 0, 0], [25, 0, 0], [50, 0.001, 0]], source="scan s.ply")
    assert str(caught.value) == ("scan s.ply: the 3 fiducials' places in the scan lie 0.000236 mm (RMS) from one line; "
                                 "they must spread >= 5 mm off it, or the rotation about the line is undetermined")


def test_a_scan_full_of_holes_is_refused_naming_them(tmp_path, capsys):
    """30 % of the sample scan's faces dropped at random: it blamed the registration, which is fine."""
    mesh = trimesh.load(SAMPLE / "scan.ply", process=False)
    kept = np.random.default_rng(1).uniform(size=len(mesh.faces)) > 0.3
    scan = tmp_path / "scan.ply"
    trimesh.Trimesh(mesh.vertices, mesh.faces[kept], process=False).export(scan)
    line = refused(tmp_path, capsys, replaced(sample_arguments(), "--scan", scan))
    start, rest = line.split(" % of the ground within 3 mm of their paths and missing ")
    assert start.startswith(f"carve import-recording: the scan {scan} shows none of the 3 recorded cuts: it has holes "
                            "there, seeing only ")
    assert 60 < float(start.rsplit(" ", 1)[1]) < 80
    assert rest.endswith("% in holes); it must see at least 99 %: fill its holes, or scan the board again")


def test_a_scan_registered_off_the_board_still_names_the_registration(tmp_path, capsys):
    """The fiducials' board places 500 mm out in x: the scan lands beside the board, with no hole in it."""
    rows = rows_of(SAMPLE / "fiducials.csv")
    for row in rows[1:]:
        row[1] = f"{float(row[1]) + 500:.4f}"
    fiducials = write_rows(tmp_path / "fiducials.csv", rows)
    assert refused(tmp_path, capsys, replaced(sample_arguments(), "--fiducials", fiducials)) == (
        f"carve import-recording: the scan {SAMPLE / 'scan.ply'} shows none of the 3 recorded cuts: it sees only 0 % of "
        "the ground within 3 mm of their paths, most of the rest outside its outline on the board (of the board's top "
        "it sees 0 %); check its registration (fiducials) and the board's size")
