"""Recording inputs of the fourth outside probe that ``carve import-recording`` read silently:

- a Motive take in which a second rigid body is also named ``Gouge`` (the reader took the second
  one's columns: every x 50 mm off), and
- a force log with one row longer than its header (the extra cells were dropped).

Each is refused in one line naming the file, the line, the columns or cells and the counts; the
valid forms beside them (a rigid body's markers sharing its name, rows written with a trailing
comma or trailing empty cells) still read and import.
"""

import csv
import shutil
from pathlib import Path

import numpy as np
import pytest

from cli_refusal import refusal
from nets.errors import RecordingError
from nets.recordings.fiducials import read_fiducials, write_fiducials
from nets.recordings.force_log import read_force_log, write_force_log
from nets.recordings.motive import read_motive_csv, write_motive_csv
from nets.recordings.plain_mocap import read_plain_mocap, write_plain_mocap
from planner.cli import main
from test_recordings_cli import SAMPLE, sample_arguments

RULE = "every row needs one cell per column"
NAMED_ONCE = "each rigid body must have a name of its own (rename one in Motive and export the take again)"


def rows_of(path) -> list[list[str]]:
    with Path(path).open(newline="", encoding="utf-8") as file:
        return list(csv.reader(file))


def write_rows(path, rows, terminator="\n"):
    with Path(path).open("w", newline="", encoding="utf-8") as file:
        csv.writer(file, lineterminator=terminator).writerows(rows)
    return path


def poses(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    quaternion = rng.normal(size=(n, 4))
    return rng.uniform(-500.0, 500.0, (n, 3)), quaternion / np.linalg.norm(quaternion, axis=1, keepdims=True)


def motive_take(path, bodies=("Gouge", "Board", "Spare"), n=6, seed=0, markers=None):
    """A Motive take of the named rigid bodies (IDs 1, 2, 3...: 7 columns each from column 3)."""
    time_s = np.arange(n) / 100.0
    return write_motive_csv(path, time_s, 100.0, {name: poses(n, seed + k) for k, name in enumerate(bodies)},
                            markers)


# ---- Motive: one name, two rigid bodies ------------------------------------------------------------

@pytest.mark.parametrize("name, first", [("Gouge", "ID 1 in columns 3 to 9"), ("Board", "ID 2 in columns 10 to 16")])
def test_a_take_giving_one_name_to_two_rigid_bodies_is_refused(tmp_path, name, first):
    path = motive_take(tmp_path / "take.csv")
    assert set(read_motive_csv(path).bodies) == {"Gouge", "Board", "Spare"}
    rows = rows_of(path)
    rows[3] = [name if cell == "Spare" else cell for cell in rows[3]]   # line 4: the Name line
    write_rows(path, rows, "\r\n")
    with pytest.raises(RecordingError) as caught:
        read_motive_csv(path)
    assert str(caught.value) == (f"the Name line (line 4) of {path} gives {name!r} to two rigid bodies, {first} and "
                                 f"ID 3 in columns 17 to 23; {NAMED_ONCE}")


def test_without_an_id_line_two_rigid_bodies_of_one_name_are_still_refused(tmp_path):
    path = motive_take(tmp_path / "take.csv")
    rows = rows_of(path)
    rows[3] = ["Gouge" if cell == "Spare" else cell for cell in rows[3]]
    del rows[4]   # the ID line: the bodies cannot be told apart, so one body has each axis twice
    write_rows(path, rows, "\r\n")
    with pytest.raises(RecordingError) as caught:
        read_motive_csv(path)
    assert str(caught.value) == (f"rigid body 'Gouge' of {path} has Rotation X twice, in columns 3 and 17; each of "
                                 "a rigid body's Rotation X, Y, Z, W and Position X, Y, Z must be one column")


def test_a_rigid_bodys_markers_sharing_its_name_are_read_past(tmp_path):
    n = 6
    rng = np.random.default_rng(11)
    markers = {"Gouge:Marker1": ("Rigid Body Marker", rng.uniform(-500.0, 500.0, (n, 3))),
               "Gouge:Marker2": ("Rigid Body Marker", rng.uniform(-500.0, 500.0, (n, 3))),
               "Gouge": ("Marker", rng.uniform(-500.0, 500.0, (n, 3)))}   # a labelled marker, not a rigid body
    path = motive_take(tmp_path / "take.csv", ("Gouge", "Board"), n=n, seed=4, markers=markers)
    take = read_motive_csv(path)
    assert set(take.bodies) == {"Gouge", "Board"}
    assert np.allclose(take.body("Gouge").position_mm, poses(n, 4)[0], atol=1e-4)


def test_carve_import_recording_refuses_the_probes_second_gouge(tmp_path, capsys):
    """The probe's input: the sample take with the Gouge's columns given again under ID 9, 50 mm off in x."""
    rows = rows_of(SAMPLE / "take.csv")
    gouge = slice(2, 9)
    for k, row in enumerate(rows):
        if k >= 2 and len(row) > 2:
            extra = list(row[gouge])
            if k == 4:
                extra = ["9"] * 7
            elif k >= 7 and extra[4]:
                extra[4] = f"{float(extra[4]) + 50.0:.4f}"
            row.extend(extra)
    take = write_rows(tmp_path / "take.csv", rows, "\r\n")
    arguments = sample_arguments(scan=False)
    arguments[0] = take
    assert refusal(["import-recording", *arguments, "--out", tmp_path / "rows.csv"], capsys) == (
        f"carve import-recording: the Name line (line 4) of {take} gives 'Gouge' to two rigid bodies, ID 1 in columns "
        f"3 to 9 and ID 9 in columns 23 to 29; {NAMED_ONCE}")
    assert not (tmp_path / "rows.csv").exists()


# ---- rows with more or fewer cells than the header -------------------------------------------------

def force_log(path, n=8, seed=1, torque=False):
    rng = np.random.default_rng(seed)
    return write_force_log(path, np.arange(n) / 400.0, rng.normal(0.0, 5.0, (n, 3)),
                           rng.normal(0.0, 0.1, (n, 3)) if torque else None)


def changed(path, line: int, change, terminator="\n"):
    """The CSV at ``path`` with ``change`` applied to the row on file line ``line``."""
    rows = rows_of(path)
    rows[line - 1] = change(rows[line - 1])
    return write_rows(path, rows, terminator)


def test_a_force_log_row_longer_than_its_header_is_refused(tmp_path):
    path = changed(force_log(tmp_path / "force.csv"), 4, lambda row: row + ["", "1.5", "2.5"])
    with pytest.raises(RecordingError) as caught:
        read_force_log(path)
    assert str(caught.value) == (f"line 4 of force log {path} has 7 cells but its header (line 1) has 4; cell 6 is "
                                 f"'1.5', past the header's last column: {RULE}")


@pytest.mark.parametrize("torque, cells, column", [(False, 3, "4 (fz_n)"), (True, 5, "6 (ty_n_m)")])
def test_a_force_log_row_shorter_than_its_header_is_refused(tmp_path, torque, cells, column):
    path = changed(force_log(tmp_path / "force.csv", torque=torque), 5, lambda row: row[:cells])
    width = 7 if torque else 4
    with pytest.raises(RecordingError) as caught:
        read_force_log(path)
    assert str(caught.value) == (f"line 5 of force log {path} has {cells} cells but its header (line 1) has {width}; "
                                 f"it ends before column {column}: {RULE}")


def test_carve_import_recording_refuses_the_probes_longer_force_row(tmp_path, capsys):
    force = changed(shutil.copy(SAMPLE / "force.csv", tmp_path / "force.csv"), 101,
                    lambda row: row + ["7", "8", "9", "10", "11", "12"])
    arguments = sample_arguments(scan=False)
    arguments[arguments.index("--force") + 1] = force
    assert refusal(["import-recording", *arguments, "--out", tmp_path / "rows.csv"], capsys) == (
        f"carve import-recording: line 101 of force log {force} has 10 cells but its header (line 1) has 4; cell 5 "
        f"is '7', past the header's last column: {RULE}")
    assert not (tmp_path / "rows.csv").exists()


def plain_take(path):
    return write_plain_mocap(path, np.arange(4) / 100.0, {"Tool": poses(4, 2)})


def fiducials(path):
    board = np.random.default_rng(3).uniform(0.0, 100.0, (4, 3))
    return write_fiducials(path, board, board + 500.0)


@pytest.mark.parametrize("write, read, described, line, cells, width", [
    (plain_take, read_plain_mocap, "", 3, 10, 9),
    (fiducials, read_fiducials, "fiducials file ", 3, 8, 7),
    (lambda path: motive_take(path, ("Tool",)), read_motive_csv, "", 9, 10, 9),
])
def test_every_recording_csv_refuses_a_row_longer_than_its_header(tmp_path, write, read, described, line, cells,
                                                                 width):
    path = changed(write(tmp_path / "file.csv"), line, lambda row: row + ["1.5"])
    header_line = 7 if read is read_motive_csv else 1
    with pytest.raises(RecordingError) as caught:
        read(path)
    assert str(caught.value) == (f"line {line} of {described}{path} has {cells} cells but its header (line "
                                 f"{header_line}) has {width}; cell {cells} is '1.5', past the header's last "
                                 f"column: {RULE}")


@pytest.mark.parametrize("write, read, described, line, column", [
    (plain_take, read_plain_mocap, "", 3, "6 (qw)"),
    (fiducials, read_fiducials, "fiducials file ", 3, "6 (y_scan)"),
    (lambda path: motive_take(path, ("Tool",)), read_motive_csv, "", 9, "6 (Rotation W of rigid body 'Tool')"),
])
def test_every_recording_csv_refuses_a_row_shorter_than_its_header(tmp_path, write, read, described, line, column):
    path = changed(write(tmp_path / "file.csv"), line, lambda row: row[:5])
    header_line, width = (7, 9) if read is read_motive_csv else (1, len(rows_of(path)[0]))
    with pytest.raises(RecordingError) as caught:
        read(path)
    assert str(caught.value) == (f"line {line} of {described}{path} has 5 cells but its header (line {header_line}) "
                                 f"has {width}; it ends before column {column}: {RULE}")


# ---- the valid forms: trailing commas, dropped frames ---------------------------------------------

def trailing(header_cells: int, row_cells: int, header_line: int = 1):
    """A change adding ``header_cells`` empty cells to the header line and ``row_cells`` to every other."""
    def change(rows):
        return [row + [""] * (header_cells if k + 1 == header_line else row_cells if row else 0)
                for k, row in enumerate(rows)]
    return change


TRAILING = [(0, 1), (0, 3), (1, 0), (1, 1), (2, 1)]


@pytest.mark.parametrize("header_cells, row_cells", TRAILING)
def test_force_logs_written_with_trailing_commas_still_read(tmp_path, header_cells, row_cells):
    path = force_log(tmp_path / "force.csv", torque=True)
    expected = read_force_log(path)
    write_rows(path, trailing(header_cells, row_cells)(rows_of(path)))
    log = read_force_log(path)
    assert np.array_equal(log.time_s, expected.time_s) and np.array_equal(log.force_n, expected.force_n)


@pytest.mark.parametrize("header_cells, row_cells", TRAILING)
def test_takes_and_fiducials_written_with_trailing_commas_still_read(tmp_path, header_cells, row_cells):
    plain = plain_take(tmp_path / "plain.csv")
    motive = motive_take(tmp_path / "motive.csv", ("Tool", "Board"))
    board = fiducials(tmp_path / "fiducials.csv")
    expected = read_plain_mocap(plain), read_motive_csv(motive), read_fiducials(board)
    write_rows(plain, trailing(header_cells, row_cells)(rows_of(plain)))
    write_rows(motive, trailing(header_cells, row_cells, header_line=7)(rows_of(motive)), "\r\n")
    write_rows(board, trailing(header_cells, row_cells)(rows_of(board)))
    for read, path, before in zip((read_plain_mocap, read_motive_csv), (plain, motive), expected):
        after = read(path)
        assert set(after.bodies) == set(before.bodies)
        for name, track in before.bodies.items():
            assert np.array_equal(after.body(name).position_mm, track.position_mm)
            assert np.array_equal(after.body(name).quaternion_xyzw, track.quaternion_xyzw)
    assert all(np.array_equal(a, b) for a, b in zip(read_fiducials(board), expected[2]))


def test_a_dropped_frame_written_as_empty_cells_still_reads_as_dropped(tmp_path):
    position, quaternion = poses(5, 6)
    position[2], quaternion[2] = np.nan, np.nan
    path = write_motive_csv(tmp_path / "take.csv", np.arange(5) / 100.0, 100.0, {"Tool": (position, quaternion)})
    assert read_motive_csv(path).body("Tool").tracked.tolist() == [True, True, False, True, True]


def test_the_sample_with_trailing_commas_imports_as_the_sample_does(tmp_path, capsys):
    """The valid form end to end: a take and force log written with one trailing empty cell a row (as
    some loggers and spreadsheets write them) import to exactly the rows of the unchanged files."""
    plain_rows = tmp_path / "plain.csv"
    assert main([str(a) for a in ["import-recording", *sample_arguments(scan=False), "--out", plain_rows]]) == 0
    take = write_rows(tmp_path / "take.csv", [row + [""] if k >= 6 else row
                                              for k, row in enumerate(rows_of(SAMPLE / "take.csv"))], "\r\n")
    force = write_rows(tmp_path / "force.csv", [row + [""] for row in rows_of(SAMPLE / "force.csv")])
    arguments = sample_arguments(scan=False)
    arguments[0] = take
    arguments[arguments.index("--force") + 1] = force
    trailed_rows = tmp_path / "trailed.csv"
    assert main([str(a) for a in ["import-recording", *arguments, "--out", trailed_rows]]) == 0
    capsys.readouterr()
    assert trailed_rows.read_text() == plain_rows.read_text()


def test_a_scan_grid_past_the_bound_is_refused_before_any_ray_is_cast():
    """The fourth probe's traceback: a 5000 x 5000 mm board at 0.5 mm asked 1e8 rays of the scan sampler."""
    from nets.recordings.scan import MAX_SCAN_PIXELS, ScanError, _grid_shape

    with pytest.raises(ScanError, match=r"scan s.ply: a 5000 x 5000 mm board at 0.5 mm pixels is 1e\+08 scan pixels, one "
                                        r"ray cast through the mesh each; at most 16,000,000 are sampled"):
        _grid_shape(5000.0, 5000.0, 0.5, "scan s.ply")
    assert _grid_shape(2000.0, 2000.0, 0.5, "scan s.ply") == (4000, 4000) and 4000 * 4000 <= MAX_SCAN_PIXELS
