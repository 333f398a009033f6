"""``carve import-recording`` on the shipped sample recording, and ``carve dataset`` accepting its rows."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_refusal import with_options
from nets.dataset import load_dataset
from nets.recordings.mocap import read_mocap
from nets.recordings.sample_recording import write_sample_recording

SAMPLE = Path(__file__).parent / "fixtures" / "recording"
TRUTH = json.loads((SAMPLE / "truth.json").read_text())


def carve(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "planner.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def approximately(value):
    """``value`` with every float compared to a relative 1e-9."""
    if isinstance(value, dict):
        return {key: approximately(item) for key, item in value.items()}
    if isinstance(value, list):
        return [approximately(item) for item in value]
    return pytest.approx(value, rel=1e-9) if isinstance(value, float) else value


def sample_arguments(*, scan=True):
    board = TRUTH["board"]
    arguments = [SAMPLE / "take.csv", "--force", SAMPLE / "force.csv", "--pivot", SAMPLE / "pivot.csv",
                 "--tool-body", TRUTH["bodies"]["tool"], "--board-body", TRUTH["bodies"]["board"],
                 f"--board-axes={board['axes']}", "--board-origin-mm", *board["origin_mm"],
                 "--board-length-mm", board["length_mm"], "--board-width-mm", board["width_mm"],
                 "--grain-deg", board["grain_direction_deg"]]
    if scan:
        arguments += ["--scan", SAMPLE / "scan.ply", "--fiducials", SAMPLE / "fiducials.csv"]
    return arguments


@pytest.fixture(scope="module")
def sample_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("import") / "sample.csv"
    done = carve("import-recording", *sample_arguments(), "--out", out)
    assert done.returncode == 0, done.stderr
    assert "3 cuts" in done.stdout and "scan registered by fiducials" in done.stdout
    return out


def test_the_sample_is_small():
    assert sum(path.stat().st_size for path in SAMPLE.iterdir()) < 1_000_000


def test_carve_dataset_accepts_the_imported_sample(sample_rows):
    done = carve("dataset", sample_rows)
    assert done.returncode == 0, done.stderr
    assert "frames in 3 cuts, 1 session" in done.stdout and "recorded" in done.stdout


def test_the_sample_rows_match_its_truth(sample_rows):
    """Per cut: grain angle within 5 deg (the heading's noise, a degree or two, over every
    frame), tracked length within 4 mm and carved length within 2 mm (see
    tests/test_recordings_import.py for how those follow from the noise), and the stalled
    stroke alone labelled tool-damaging."""
    data = load_dataset(sample_rows)
    assert data.n_cuts == len(TRUTH["cuts"])
    assert set(data["outcome_source"]) == {"scan"}
    for k, cut in enumerate(TRUTH["cuts"]):
        rows = data.cut_index == k
        assert abs(np.mean(data["grain_angle_deg"][rows]) - cut["grain_angle_deg"]) < 5.0
        assert abs(data["target_length_mm"][rows][0] - cut["tracked_length_mm"]) < 4.0
        assert abs(data["length_mm"][rows][0] - cut["carved_length_mm"]) < 2.0
        assert bool(data["tool_damaging"][rows].any()) == cut["stalled"]


def test_without_a_scan_the_outcomes_come_from_the_track(tmp_path):
    done = carve("import-recording", *sample_arguments(scan=False), "--clock-offset-s", TRUTH["clock_offset_s"],
                 "--out", tmp_path / "track.csv")
    assert done.returncode == 0, done.stderr
    assert "clock offset +0.4370 s, as given" in done.stdout
    data = load_dataset(tmp_path / "track.csv")
    assert set(data["outcome_source"]) == {"track"}
    np.testing.assert_array_equal(data["depth_mm"], data["target_depth_mm"])


@pytest.mark.parametrize("change, message", [
    (["--force", "missing.csv"], "force log missing.csv does not exist"),
    (["--board-axes", "x,y,y"], "board axes 'x,y,y' do not form a right-handed frame"),
    (["--tool-body", "Chisel"], "has no rigid body named 'Chisel'; its rigid bodies are 'Gouge'"),
    # probe 8: refused as 'no cut found ... check the board frame, the tip and the body names'
    (["--tool-body", TRUTH["bodies"]["board"]],
     f"carve import-recording: tool_body (--tool-body) and board_body (--board-body) are both "
     f"{TRUTH['bodies']['board']!r}; the tool and the board are two rigid bodies of the recording: name each by its "
     "own\n"),
])
def test_bad_input_is_refused_in_one_line_and_writes_nothing(tmp_path, change, message):
    done = carve("import-recording", *with_options(sample_arguments(scan=False), change), "--out",
                 tmp_path / "rows.csv", cwd=tmp_path)
    assert done.returncode != 0 and done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1 and message in done.stderr
    assert not (tmp_path / "rows.csv").exists()


def test_the_sample_regenerates_as_shipped(tmp_path):
    write_sample_recording(tmp_path)
    # the same draws and the same arithmetic; a CPU's own exp or tan may differ in the last bit
    assert json.loads((tmp_path / "truth.json").read_text()) == approximately(TRUTH)
    for name in ("take.csv", "pivot.csv"):
        shipped, again = read_mocap(SAMPLE / name), read_mocap(tmp_path / name)
        for body in shipped.bodies:
            np.testing.assert_allclose(again.body(body).position_mm, shipped.body(body).position_mm, atol=2e-4)
    for name in ("force.csv", "fiducials.csv"):
        shipped = np.genfromtxt(SAMPLE / name, delimiter=",", skip_header=1)
        np.testing.assert_allclose(np.genfromtxt(tmp_path / name, delimiter=",", skip_header=1), shipped, atol=2e-3)
    assert (tmp_path / "scan.ply").stat().st_size == (SAMPLE / "scan.ply").stat().st_size
