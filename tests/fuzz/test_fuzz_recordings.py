"""Fuzzing the recording readers: motion capture (Motive's export and the plain layout), force logs,
fiducials, scans, and ``carve import-recording`` end to end.

Each input starts as a file of the sample recording that ships under ``tests/fixtures/recording``
(the plain take is written from its pivot recording) and is then changed: cells replaced by huge,
NaN, infinite or non-numeric text, lines deleted, repeated or cut short, the bytes damaged.
``carve import-recording`` must leave a whole dataset or no file at all.
"""

import contextlib
import csv
import io
import tempfile
from pathlib import Path

import pytest
from hypothesis import strategies as st

from fuzz_harness import TIME_LIMIT_S, read_or_refuse, record, run_fuzz, time_limit
from fuzz_inputs import damaged
from nets.recordings.fiducials import read_fiducials
from nets.recordings.force_log import read_force_log
from nets.recordings.mocap import read_mocap
from nets.recordings.plain_mocap import write_plain_mocap
from nets.recordings.scan import load_scan
from planner.cli import main

SAMPLE = Path(__file__).resolve().parents[1] / "fixtures" / "recording"
AWKWARD_CELLS = ["", "nan", "inf", "-inf", "1e309", "1" + "0" * 400, "abc", "-0", "0", "1e-320", '"', "\u00e9",
                 "Millimeters", "Meters", "Quaternion", "XYZ", "Rigid Body", "Marker", "Position", "Rotation", "X",
                 "Frame", "Time (Seconds)", "time_s", "Tool", "Board"]


def _plain_take() -> bytes:
    recording = read_mocap(SAMPLE / "pivot.csv")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "plain.csv"
        write_plain_mocap(path, recording.time_s, {name: (track.position_mm, track.quaternion_xyzw)
                                                   for name, track in recording.bodies.items()})
        return path.read_bytes()


#: The sample's files, read once: name -> bytes.
FILES = {name: (SAMPLE / name).read_bytes() for name in ("take.csv", "pivot.csv", "force.csv", "fiducials.csv",
                                                         "scan.ply")}
FILES["plain.csv"] = _plain_take()


@st.composite
def changed_csv(draw, data: bytes):
    """A CSV file with a few cells replaced, lines deleted, repeated or cut short, then perhaps bytes damaged."""
    rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
    for _ in range(draw(st.integers(0, 4))):
        k = draw(st.integers(0, len(rows) - 1))
        kind = draw(st.sampled_from(["cell", "cell", "delete", "repeat", "short", "long"]))
        if kind == "cell" and rows[k]:
            rows[k][draw(st.integers(0, len(rows[k]) - 1))] = draw(st.sampled_from(AWKWARD_CELLS) | st.text(max_size=6))
        elif kind == "delete":
            del rows[k]
        elif kind == "repeat":
            rows.insert(k, list(rows[k]))
        elif kind == "short":
            rows[k] = rows[k][:draw(st.integers(0, len(rows[k])))]
        elif kind == "long":
            rows[k] = rows[k] + ["1"]
        if not rows:
            break
    text = io.StringIO()
    csv.writer(text, lineterminator="\n").writerows(rows)
    return draw(damaged(text.getvalue().encode("utf-8"), 2))


def _read(reader, name, data, read):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        path.write_bytes(data)
        return read_or_refuse(reader, lambda: read(path))[0]


def read_take(data):
    _read("motion capture, Motive (read_mocap)", "take.csv", data, read_mocap)


def read_plain(data):
    _read("motion capture, plain (read_mocap)", "plain.csv", data, read_mocap)


def read_force(data):
    _read("force log (read_force_log)", "force.csv", data, read_force_log)


def read_marks(data):
    _read("fiducials (read_fiducials)", "fiducials.csv", data, read_fiducials)


def read_scan(data):
    board, scan = read_fiducials(SAMPLE / "fiducials.csv")
    _read("scan (load_scan)", "scan.ply", data, lambda path: load_scan(
        path, board_length_mm=140.0, board_width_mm=90.0, pixel_mm=1.0, fiducials_board_mm=board,
        fiducials_scan_mm=scan))


def test_motive_takes_load_or_are_refused():
    run_fuzz(read_take, 40, data=changed_csv(FILES["take.csv"]))


def test_plain_takes_load_or_are_refused():
    run_fuzz(read_plain, 40, data=changed_csv(FILES["plain.csv"]))


def test_force_logs_load_or_are_refused():
    run_fuzz(read_force, 40, data=changed_csv(FILES["force.csv"]))


def test_fiducials_load_or_are_refused():
    run_fuzz(read_marks, 40, data=changed_csv(FILES["fiducials.csv"]))


def test_scans_load_or_are_refused():
    run_fuzz(read_scan, 25, data=damaged(FILES["scan.ply"], 6))


# ---- carve import-recording ----------------------------------------------------------------------

@st.composite
def sessions(draw):
    """The sample's files, one of them changed."""
    files = dict(FILES)
    name = draw(st.sampled_from(["take.csv", "pivot.csv", "force.csv", "fiducials.csv", "scan.ply"]))
    files[name] = draw(damaged(files[name], 6) if name == "scan.ply" else changed_csv(files[name]))
    return files


def import_session(files):
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        for file_name, data in files.items():
            (folder / file_name).write_bytes(data)
        out = folder / "out" / "rows.csv"
        out.parent.mkdir()
        arguments = ["import-recording", str(folder / "take.csv"), "--force", str(folder / "force.csv"),
                     "--pivot", str(folder / "pivot.csv"), "--scan", str(folder / "scan.ply"),
                     "--fiducials", str(folder / "fiducials.csv"), "--tool-body", "Gouge", "--board-body", "Board",
                     "--board-length-mm", "140", "--board-width-mm", "90", "--board-axes=x,-z,y",
                     "--board-origin-mm", "-70", "-15", "45", "--out", str(out)]   # as truth.json gives them
        stderr = io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()), \
                time_limit(TIME_LIMIT_S, "carve import-recording"):
            status = main(arguments)
        record("carve import-recording", refused=status != 0)
        left = sorted(p.name for p in out.parent.iterdir())
        if status == 0:
            assert left == ["rows.csv"], left
        else:
            assert left == [], f"carve import-recording failed ({stderr.getvalue().strip()}) but left {left}"
            assert stderr.getvalue().count("\n") == 1 and stderr.getvalue().startswith("carve import-recording: ")


def test_carve_import_recording_writes_whole_or_nothing():
    run_fuzz(import_session, 10, files=sessions())


@pytest.mark.slow
def test_recording_readers_more():
    run_fuzz(read_take, 200, data=changed_csv(FILES["take.csv"]))
    run_fuzz(read_plain, 200, data=changed_csv(FILES["plain.csv"]))
    run_fuzz(read_force, 200, data=changed_csv(FILES["force.csv"]))
    run_fuzz(read_marks, 200, data=changed_csv(FILES["fiducials.csv"]))
    run_fuzz(read_scan, 100, data=damaged(FILES["scan.ply"], 6))
    run_fuzz(import_session, 40, files=sessions())
