"""Motion-capture files: Motive's CSV export and the plain layout, read back, and refused with the reason."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from nets.errors import RecordingError
from nets.recordings.mocap import read_mocap
from nets.recordings.motive import write_motive_csv
from nets.recordings.plain_mocap import write_plain_mocap

RATE_HZ = 120.0


def poses(n=40, seed=0):
    """A moving body: positions (mm) and unit quaternions (x, y, z, w), some frames lost."""
    rng = np.random.default_rng(seed)
    position = np.cumsum(rng.normal(0.0, 1.0, (n, 3)), axis=0) + [500.0, 800.0, -200.0]
    quaternion = Rotation.from_rotvec(rng.normal(0.0, 0.5, (n, 3))).as_quat()
    lost = np.zeros(n, dtype=bool)
    lost[[k for k in (3, 10, 11, 12) if k < n]] = True
    position[lost] = np.nan
    quaternion[lost] = np.nan
    return position, quaternion


def take(path, units="Millimeters", n=40, markers=None):
    time = np.arange(n) / RATE_HZ
    tool, board = poses(n, 0), poses(n, 1)
    write_motive_csv(path, time, RATE_HZ, {"Tool": tool, "Board": board}, markers, length_units=units)
    return tool, board


def rewritten(path, line, column, value):
    """The file with one cell (1-based line and column) replaced."""
    lines = path.read_text().splitlines()
    cells = lines[line - 1].split(",")
    cells[column - 1] = value
    lines[line - 1] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("units, scale", [("Millimeters", 1.0), ("Centimeters", 10.0), ("Meters", 1000.0)])
def test_motive_take_reads_back_in_mm_with_its_dropped_frames(tmp_path, units, scale):
    tool, board = take(tmp_path / "take.csv", units)
    recording = read_mocap(tmp_path / "take.csv")
    assert recording.frame_rate_hz == RATE_HZ
    assert set(recording.bodies) == {"Tool", "Board"}
    track = recording.body("Tool")
    assert track.tracked.tolist() == np.isfinite(tool[0][:, 0]).tolist()
    seen = track.tracked
    # written with 4 decimals in mm (7 in m): within 1e-4 mm, whatever the unit
    np.testing.assert_allclose(track.position_mm[seen], tool[0][seen], atol=1e-4 * scale)
    # written with 6 decimals: the same rotation up to the quaternion's sign
    dot = np.abs(np.sum(track.quaternion_xyzw[seen] * tool[1][seen], axis=1))
    np.testing.assert_allclose(dot, 1.0, atol=1e-5)


def test_unlabelled_and_rigid_body_markers_are_ignored(tmp_path):
    n = 40
    stray = np.full((n, 3), np.nan)
    stray[::3] = [100.0, 200.0, 300.0]
    markers = {"Tool:Marker1": ("Rigid Body Marker", np.zeros((n, 3))), "Unlabeled 1000": ("Marker", stray)}
    tool, _ = take(tmp_path / "take.csv", markers=markers)
    recording = read_mocap(tmp_path / "take.csv")
    assert set(recording.bodies) == {"Tool", "Board"}
    np.testing.assert_allclose(recording.body("Tool").position_mm[0], tool[0][0], atol=1e-4)


def test_plain_layout_reads_back_with_empty_cells_and_missing_rows(tmp_path):
    n = 30
    time = np.arange(n) / 100.0
    tool = poses(n, 2)
    path = write_plain_mocap(tmp_path / "take.csv", time, {"Tool": tool, "Board": poses(n, 3)})
    lines = path.read_text().splitlines()
    # drop the Board's rows of the 6th sample altogether: a body may simply have no row there
    path.write_text("\n".join(line for line in lines if not line.startswith(f"{time[5]:.6f},Board")) + "\n")
    recording = read_mocap(path)
    assert recording.frame_rate_hz == pytest.approx(100.0)
    assert not recording.body("Board").tracked[5] and recording.body("Board").tracked[6]
    track = recording.body("Tool")
    assert track.tracked.tolist() == np.isfinite(tool[0][:, 0]).tolist()
    np.testing.assert_allclose(track.position_mm[track.tracked], tool[0][track.tracked], atol=1e-4)
    dot = np.abs(np.sum(track.quaternion_xyzw[track.tracked] * tool[1][track.tracked], axis=1))
    np.testing.assert_allclose(dot, 1.0, atol=1e-6)


def test_a_missing_rigid_body_is_refused_with_the_names_there_are(tmp_path):
    take(tmp_path / "take.csv")
    recording = read_mocap(tmp_path / "take.csv")
    with pytest.raises(RecordingError, match="has no rigid body named 'Gouge'; its rigid bodies are 'Tool', 'Board'"):
        recording.body("Gouge")


# Line numbers of a take written by write_motive_csv: 1 settings, 2 blank, 3 Type, 4 Name, 5 ID,
# 6 Rotation/Position, 7 the axis line, 8 the first frame.
@pytest.mark.parametrize("line, column, value, message", [
    (8, 5, "abc", "Rotation Z of rigid body 'Tool' in line 8, column 5 of .* is 'abc'; it must be a finite number"),
    (9, 8, "nan", "Position Y of rigid body 'Tool' in line 9, column 8 .* is 'nan'; it must be a finite number"),
    (10, 2, "", "Time \\(Seconds\\) in line 10, column 2 of .* is empty"),
    (7, 2, "Seconds", "has no Time column: column 2 of line 7 is 'Seconds'"),
    (1, 16, "Inches", "Length Units in line 1 of .* is 'Inches'; it must be one of Millimeters, Centimeters, Meters"),
    (1, 14, "XYZ", "Rotation Type in line 1 of .* is 'XYZ'; only 'Quaternion' is read"),
    (1, 1, "Take", "is neither a Motive CSV export"),
    (7, 9, "", "rigid body 'Tool' of .* has no Position Z column"),
])
def test_a_malformed_motive_take_is_refused_naming_line_column_and_value(tmp_path, line, column, value, message):
    take(tmp_path / "take.csv")
    path = rewritten(tmp_path / "take.csv", line, column, value)
    with pytest.raises(RecordingError, match=message):
        read_mocap(path)


def test_time_going_backwards_names_both_lines(tmp_path):
    take(tmp_path / "take.csv")
    path = rewritten(tmp_path / "take.csv", 12, 2, "0.001")
    with pytest.raises(RecordingError, match=r"time in line 12 of .* is 0.001 s, not after 0.025 s in line 11; "
                                             "time must strictly increase"):
        read_mocap(path)


def test_a_take_too_short_or_off_its_frame_rate_is_refused(tmp_path):
    take(tmp_path / "short.csv", n=1)
    with pytest.raises(RecordingError, match="has 1 frame\\(s\\); a recording needs at least 2"):
        read_mocap(tmp_path / "short.csv")
    take(tmp_path / "take.csv")
    path = rewritten(tmp_path / "take.csv", 1, 8, "100.000000")
    with pytest.raises(RecordingError, match="samples of .* are 0.008333 s apart but its header states 100 Hz"):
        read_mocap(path)


def test_a_quaternion_that_is_not_a_rotation_is_refused(tmp_path):
    take(tmp_path / "take.csv")
    path = rewritten(tmp_path / "take.csv", 9, 6, "3.0")
    with pytest.raises(RecordingError, match="orientation of rigid body 'Tool' in line 9 of .* has quaternion norm"):
        read_mocap(path)


def test_the_plain_layout_names_its_missing_columns_and_bad_cells(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("time_s,body,x_mm,y_mm,z_mm,qw\n0,Tool,1,2,3,1\n")
    with pytest.raises(RecordingError, match="has no qx, qy, qz column"):
        read_mocap(path)
    path.write_text("time_s,body,x_mm,y_mm,z_mm,qw,qx,qy,qz\n0,Tool,1,2,3,1,0,0,0\n0.01,Tool,1,2,three,1,0,0,0\n")
    with pytest.raises(RecordingError, match="z_mm in line 3, column 5 of .* is 'three'"):
        read_mocap(path)
    times = [0.0, 0.01, 0.02, 0.03, 0.0437, 0.05, 0.06, 0.07]
    path.write_text("time_s,body,x_mm,y_mm,z_mm,qw,qx,qy,qz\n" + "".join(f"{t},Tool,1,2,3,1,0,0,0\n" for t in times))
    with pytest.raises(RecordingError, match="time_s in line 6 .* is 0.0437 s, off the even grid of 0.01 s"):
        read_mocap(path)


@pytest.mark.parametrize("content, message", [
    (None, "does not exist"),
    (b"\xff\xfe\x00bad", "is not UTF-8 text"),
    (b"", "is neither a Motive CSV export"),
])
def test_unreadable_files_are_refused(tmp_path, content, message):
    path = tmp_path / "take.csv"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(RecordingError, match=message):
        read_mocap(path)
