"""Recording inputs of the twelfth outside probe that ``carve import-recording`` accepted silently or
refused for the wrong reason (issue 14).

Each case is the shipped sample recording (tests/fixtures/recording, written by
nets.recordings.sample_recording) with one thing changed as the probe changed it; the refusal is
one line naming the file, the value and the rule. The sample itself still imports unchanged
(tests/test_recordings_cli.py).
"""

from test_probe11_recordings import refused, replaced, rows_of, write_rows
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
