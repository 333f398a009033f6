"""Every reader checks what it is given before reading: no device, pipe or oversized file is read (issue 14)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import nets.dataset
from nets.bundle import ModelBundle
from nets.dataset import load_dataset
from nets.errors import DatasetError, NetsError, RecordingError
from nets.recordings.csv_cells import read_csv_rows
from planner.errors import PlannerError
from planner.plan import Plan
from planner.rapid.reader import RapidSyntaxError, read_text

needs_dev_zero = pytest.mark.skipif(not Path("/dev/zero").is_char_device(), reason="no /dev/zero here")


@needs_dev_zero
@pytest.mark.parametrize("read, error", [(load_dataset, DatasetError), (Plan.load, PlannerError),
                                         (read_text, RapidSyntaxError),
                                         (lambda p: read_csv_rows(p, "force log"), RecordingError)])
def test_a_device_is_refused_before_it_is_read(read, error):
    with pytest.raises(error, match=r"^.*/dev/zero is a character device, not a file; only files are read"):
        read("/dev/zero")


def test_a_pipe_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "rows.csv"
    os.mkfifo(fifo)
    (tmp_path / "bundle").mkdir()
    os.mkfifo(tmp_path / "bundle" / "manifest.json")
    for read in (load_dataset, Plan.load, read_text):
        with pytest.raises(Exception, match="is a pipe, not a file"):
            read(fifo)
    with pytest.raises(NetsError, match="manifest .*manifest.json is a pipe, not a file"):
        ModelBundle.load(tmp_path / "bundle")


def test_a_file_over_the_limit_is_refused_naming_its_size_and_the_limit(tmp_path, monkeypatch):
    path = tmp_path / "rows.csv"
    path.write_text("x" * 2000)
    monkeypatch.setattr(nets.dataset, "MAX_DATASET_BYTES", 1024)
    with pytest.raises(DatasetError, match=r"rows.csv is 2000 bytes \(0.0 MiB\); the limit is 1024 bytes"):
        load_dataset(path)


@needs_dev_zero
@pytest.mark.parametrize("argv, what", [(["dataset", "/dev/zero"], "cut dataset"),
                                        (["check-rapid", "/dev/zero"], "RAPID module"),
                                        (["evaluate", "/dev/zero", "--target", "pattern:flutes"], "plan")])
def test_the_command_line_refuses_a_device_in_one_line(argv, what):
    done = subprocess.run([sys.executable, "-m", "planner.cli", *argv], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == [
        f"carve {argv[0]}: {what} /dev/zero is a character device, not a file; only files are read (their size is "
        "checked first)"]
