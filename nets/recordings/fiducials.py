"""The fiducials file of a scan: each fiducial's place on the board and where the scan found it.

Layout (one row per fiducial, at least three not on a line; a ``name`` column is optional)::

    name,x_board_mm,y_board_mm,z_board_mm,x_scan,y_scan,z_scan
    corner-a,5.0,5.0,0.0,812.113,-40.201,1203.998

Board places are in the board frame (mm); scan places are in the scan's own frame and its
length unit (the unit given to the scan, mm by default). A name given to two rows is refused:
the fit would count that fiducial twice, or take two places for one point. A name must print as
itself (no control or format characters), as a dataset's text cells must.
"""

import numpy as np

from nets.dataset_cells import PRINTABLE_TEXT, printable_cells
from nets.errors import RecordingError
from nets.recordings.csv_cells import (is_blank, numeric_cells, read_csv_rows, refuse_repeated_columns,
                                       rows_fitted_to_header)
from robot_model.files import atomic_output

FIDUCIAL_COLUMNS = ("x_board_mm", "y_board_mm", "z_board_mm", "x_scan", "y_scan", "z_scan")


def read_fiducials(path) -> tuple[np.ndarray, np.ndarray]:
    """The fiducials of a scan.

    Returns
    -------
    board_mm, scan : ndarray, shape (k, 3)
        Places on the board (mm) and in the scan (its units).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "fiducials.csv"
    >>> _ = write_fiducials(path, np.eye(3), 2.0 * np.eye(3))
    >>> board, scan = read_fiducials(path)
    >>> board[1].tolist(), scan[1].tolist()
    ([0.0, 1.0, 0.0], [0.0, 2.0, 0.0])
    """
    source = str(path)
    rows, lines = read_csv_rows(path, "fiducials file")
    kept = [(row, line) for row, line in zip(rows, lines) if not is_blank(row)]
    if not kept:
        raise RecordingError(f"fiducials file {source} is empty; it needs the header {','.join(FIDUCIAL_COLUMNS)}")
    header, header_line = kept[0]
    refuse_repeated_columns(header, header_line, f"fiducials file {source}")
    missing = [name for name in FIDUCIAL_COLUMNS if name not in header]
    if missing:
        raise RecordingError(f"the header (line {header_line}) of fiducials file {source} has no "
                             f"{', '.join(missing)} column; it needs {','.join(FIDUCIAL_COLUMNS)}")
    data_lines = [line for _, line in kept[1:]]
    data = rows_fitted_to_header([row for row, _ in kept[1:]], data_lines, header, header_line,
                                 f"fiducials file {source}")
    if "name" in header:
        names = [row[header.index("name")] for row in data]
        _refuse_hidden_characters(names, header.index("name"), data_lines, source)
        _refuse_repeated_names(names, data_lines, source)
    values = np.column_stack([
        numeric_cells([row[header.index(name)] for row in data], name, header.index(name), data_lines, source,
                      allow_empty=False) for name in FIDUCIAL_COLUMNS]) if data else np.zeros((0, 6))
    return values[:, :3], values[:, 3:]


def _refuse_hidden_characters(names: list[str], column: int, lines: list[int], source: str) -> None:
    """Refuse a name holding a control or format character (a NUL, an escape, a direction override): it
    prints as something else in a refusal or a report, as the text cells of a dataset are held to."""
    printable = printable_cells(np.array(names, dtype=object))
    if not printable.all():
        i = int(np.flatnonzero(~printable)[0])
        raise RecordingError(f"name in line {lines[i]}, column {column + 1} of fiducials file {source} is "
                             f"{names[i][:60]!r}; it must be {PRINTABLE_TEXT}")


def _refuse_repeated_names(names: list[str], lines: list[int], source: str) -> None:
    first_line = {}
    for name, line in zip(names, lines):
        if name and name in first_line:
            raise RecordingError(f"fiducials file {source} names {name[:60]!r} twice, in lines {first_line[name]} and "
                                 f"{line}; each fiducial must be listed once, under a name of its own")
        first_line.setdefault(name, line)


def write_fiducials(path, board_mm: np.ndarray, scan: np.ndarray):
    """Write a fiducials file; returns the path.

    Parameters
    ----------
    board_mm, scan : ndarray, shape (k, 3)
    """
    with atomic_output(path, encoding="utf-8", newline="") as file:
        file.write(",".join(("name",) + FIDUCIAL_COLUMNS) + "\n")
        for k, (on_board, in_scan) in enumerate(zip(np.asarray(board_mm), np.asarray(scan))):
            file.write(",".join([f"f{k + 1}"] + [f"{v:.4f}" for v in np.r_[on_board, in_scan]]) + "\n")
    return path
