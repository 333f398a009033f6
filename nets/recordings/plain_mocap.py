"""The plain motion-capture layout: one row per rigid body per sample, in mm and unit quaternions.

For a capture system other than Motive, or a recording converted by a script::

    time_s,body,x_mm,y_mm,z_mm,qw,qx,qy,qz
    0.000000,Tool,812.30,95.10,-40.20,0.998,0.010,-0.020,0.061
    0.000000,Board,600.00,0.00,-150.00,1.000,0.000,0.000,0.000
    0.008333,Tool,,,,,,,

``time_s`` is on the capture system's clock; positions are the body origin in the capture
volume (mm); ``qw, qx, qy, qz`` the body-to-volume rotation, scalar first (as most robotics
code writes it; Motive writes scalar last). The samples lie on an even grid; a body that was
not seen at a sample has empty pose cells there, or no row; a row with some of its pose cells
empty and others not is refused. Other columns are ignored.
"""

from collections.abc import Mapping

import numpy as np

from nets.errors import RecordingError
from nets.recordings.csv_cells import (is_blank, numeric_cells, read_csv_rows, refuse_repeated_columns,
                                       rows_fitted_to_header)
from nets.recordings.tracks import MocapRecording, PoseTrack, check_unit_quaternions
from robot_model.files import atomic_output

PLAIN_COLUMNS = ("time_s", "body", "x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz")
_GRID_TOLERANCE = 0.25  # of a sample interval
# The even grid is allocated for every body (7 floats a sample); 10 million samples is a
# 23 h take at 120 Hz and about 560 MB a body, far past any carving session.
MAX_SAMPLES = 10_000_000


def read_plain_mocap(path) -> MocapRecording:
    """A recording in the plain layout.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    MocapRecording

    Raises
    ------
    RecordingError
        When a column is missing, a row has more or fewer cells than the header, a cell is
        not a number, a body's time does not increase, the samples do not lie on an even grid,
        there are fewer than two samples, or the grid from the first sample to the last would
        hold more than ``MAX_SAMPLES``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "take.csv"
    >>> pose = (np.array([[0.0, 0.0, 5.0], [np.nan] * 3, [0.0, 0.0, 6.0]]),
    ...         np.array([[0.0, 0.0, 0.0, 1.0], [np.nan] * 4, [0.0, 0.0, 0.0, 1.0]]))
    >>> _ = write_plain_mocap(path, np.array([0.0, 0.01, 0.02]), {"Tool": pose})
    >>> take = read_plain_mocap(path)
    >>> round(take.frame_rate_hz, 6), take.body("Tool").tracked.tolist()
    (100.0, [True, False, True])
    """
    source = str(path)
    rows, lines = read_csv_rows(path, "motion-capture recording")
    kept = [(row, line) for row, line in zip(rows, lines) if not is_blank(row)]
    if not kept:
        raise RecordingError(f"{source} is empty; the plain layout needs the header "
                             f"{','.join(PLAIN_COLUMNS)} and rows")
    header, header_line = kept[0]
    refuse_repeated_columns(header, header_line, source)
    missing = [name for name in PLAIN_COLUMNS if name not in header]
    if missing:
        raise RecordingError(f"the header (line {header_line}) of {source} has no {', '.join(missing)} column; "
                             f"the plain layout needs {','.join(PLAIN_COLUMNS)}")
    data_lines = [line for _, line in kept[1:]]
    data = rows_fitted_to_header([row for row, _ in kept[1:]], data_lines, header, header_line, source)
    column = {name: header.index(name) for name in PLAIN_COLUMNS}
    cells = lambda name: [row[column[name]] for row in data]
    time_s = numeric_cells(cells("time_s"), "time_s", column["time_s"], data_lines, source, allow_empty=False)
    body = np.array(cells("body"), dtype=object)
    if (body == "").any():
        i = int(np.flatnonzero(body == "")[0])
        raise RecordingError(f"body in line {data_lines[i]}, column {column['body'] + 1} of {source} is empty; "
                             "every row must name its rigid body")
    pose = {name: numeric_cells(cells(name), name, column[name], data_lines, source, allow_empty=True)
            for name in PLAIN_COLUMNS[2:]}
    _refuse_partial_poses(pose, body, column, data_lines, source)
    grid, rate = _even_grid(time_s, body, data_lines, source)
    slot = np.rint((time_s - grid[0]) * rate).astype(np.int64)
    bodies = {}
    for name in dict.fromkeys(body):
        rows_of_body = np.flatnonzero(body == name)
        position = np.full((grid.shape[0], 3), np.nan)
        quaternion = np.full((grid.shape[0], 4), np.nan)
        position[slot[rows_of_body]] = np.column_stack([pose[k][rows_of_body] for k in ("x_mm", "y_mm", "z_mm")])
        quaternion[slot[rows_of_body]] = np.column_stack([pose[k][rows_of_body] for k in ("qx", "qy", "qz", "qw")])
        check_unit_quaternions(quaternion[slot[rows_of_body]], name, [data_lines[i] for i in rows_of_body], source)
        bodies[name] = PoseTrack(name, position, quaternion)
    return MocapRecording(grid, rate, bodies, source)


def write_plain_mocap(path, time_s: np.ndarray, rigid_bodies: Mapping):
    """Write rigid-body poses in the plain layout; returns the path.

    Parameters
    ----------
    path : str or os.PathLike
    time_s : ndarray, shape (n,)
    rigid_bodies : Mapping of str to (position_mm, quaternion_xyzw)
        Shapes (n, 3) and (n, 4), scalar last as in :class:`PoseTrack`; NaN rows are written
        with empty pose cells.

    Examples
    --------
    See :func:`read_plain_mocap`.
    """
    with atomic_output(path, encoding="utf-8", newline="") as file:
        file.write(",".join(PLAIN_COLUMNS) + "\n")
        for k, t in enumerate(time_s):
            for name, (position, quaternion) in rigid_bodies.items():
                p, q = position[k], quaternion[k]
                pose = ([""] * 7 if np.isnan(p).any() or np.isnan(q).any()
                        else [f"{v:.4f}" for v in p] + [f"{v:.7f}" for v in (q[3], q[0], q[1], q[2])])
                file.write(",".join([f"{t:.6f}", name] + pose) + "\n")
    return path


def _refuse_partial_poses(pose: dict, body: np.ndarray, column: dict, lines: list[int], source: str) -> None:
    """Refuse a row whose pose cells are neither all given nor all empty: a body not seen has none of them, and
    a position without its orientation (or a part of either) is a row cut short, not a body unseen."""
    given = np.column_stack([~np.isnan(pose[name]) for name in PLAIN_COLUMNS[2:]])
    partial = np.flatnonzero(given.any(axis=1) & ~given.all(axis=1))
    if partial.size:
        i = int(partial[0])
        empty = [name for name, cell in zip(PLAIN_COLUMNS[2:], given[i]) if not cell]
        filled = [name for name, cell in zip(PLAIN_COLUMNS[2:], given[i]) if cell]
        more = f" ({partial.size - 1} more rows so)" if partial.size > 1 else ""
        raise RecordingError(f"line {lines[i]} of {source} gives body {body[i]!r} {', '.join(filled)} but leaves "
                             f"{', '.join(empty)} empty (column {column[empty[0]] + 1}){more}; a body's pose is all "
                             "seven cells, or none where the body was not seen")


def _even_grid(time_s, body, lines, source) -> tuple[np.ndarray, float]:
    """The even sample grid the rows lie on, and its rate."""
    for name in dict.fromkeys(body):
        own = np.flatnonzero(body == name)
        step = np.diff(time_s[own])
        if (step <= 0).any():
            i = int(np.flatnonzero(step <= 0)[0])
            raise RecordingError(f"time_s of body {name!r} in line {lines[own[i + 1]]} of {source} is "
                                 f"{float(time_s[own[i + 1]])!r} s, not after {float(time_s[own[i]])!r} s in line "
                                 f"{lines[own[i]]}; each body's time must strictly increase")
    times = np.unique(time_s)
    if times.shape[0] < 2:
        raise RecordingError(f"{source} has {times.shape[0]} sample time(s); a recording needs at least 2")
    rate = 1.0 / float(np.median(np.diff(times)))
    offset = (time_s - times[0]) * rate
    off_grid = np.abs(offset - np.rint(offset)) > _GRID_TOLERANCE
    if off_grid.any():
        i = int(np.flatnonzero(off_grid)[0])
        raise RecordingError(f"time_s in line {lines[i]} of {source} is {float(time_s[i])!r} s, off the even grid of "
                             f"{1.0 / rate:.6g} s the samples lie on; a recording must be evenly sampled")
    last = int(np.argmax(time_s))
    if not np.rint(offset[last]) + 1 <= MAX_SAMPLES:
        raise RecordingError(f"time_s in line {lines[last]} of {source} is {float(time_s[last])!r} s, "
                             f"{float(time_s[last] - times[0]):.6g} s after the first sample; on its grid of "
                             f"{1.0 / rate:.6g} s that is {float(np.rint(offset[last])) + 1:.6g} samples, and a "
                             f"recording holds at most {MAX_SAMPLES}")
    n = int(np.rint(offset).max()) + 1
    return times[0] + np.arange(n) / rate, rate
