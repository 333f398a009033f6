"""Recording inputs of the eleventh outside probe that ``carve import-recording`` accepted silently or
refused for the wrong reason (issue 14).

Each case is the shipped sample recording (tests/fixtures/recording, written by
nets.recordings.sample_recording) with one thing changed as the probe changed it; the refusal is
one line naming the file, the value and the rule. The sample itself still imports unchanged
(tests/test_recordings_cli.py).
"""

import csv
from pathlib import Path

from cli_refusal import refusal
from test_recordings_cli import SAMPLE, sample_arguments


def rows_of(path) -> list[list[str]]:
    with Path(path).open(newline="", encoding="utf-8") as file:
        return list(csv.reader(file))


def write_rows(path, rows, terminator="\n"):
    with Path(path).open("w", newline="", encoding="utf-8") as file:
        csv.writer(file, lineterminator=terminator).writerows(rows)
    return path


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
