"""Read a motion-capture recording in whichever layout it is: Motive's export or the plain one."""

from nets.errors import RecordingError
from nets.recordings.csv_cells import is_blank, read_csv_rows
from nets.recordings.motive import FORMAT_MARK, read_motive_csv
from nets.recordings.plain_mocap import PLAIN_COLUMNS, read_plain_mocap
from nets.recordings.tracks import MocapRecording


def read_mocap(path) -> MocapRecording:
    """A motion-capture recording, its layout told by its first line.

    A first cell ``Format Version`` is Motive's CSV export (:mod:`nets.recordings.motive`); a
    header naming ``time_s`` and ``body`` is the plain layout (:mod:`nets.recordings.plain_mocap`).

    Raises
    ------
    RecordingError
        When the file is neither, or cannot be read as the layout it claims.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "take.csv"
    >>> _ = path.write_text("frame,x\\n0,1\\n")
    >>> read_mocap(path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    nets.errors.RecordingError: .../take.csv is neither a Motive CSV export ... nor the plain layout ...
    """
    rows, _ = read_csv_rows(path, "motion-capture recording", first_only=True)
    first = next((row for row in rows if not is_blank(row)), [])
    if first and first[0] == FORMAT_MARK:
        return read_motive_csv(path)
    if "time_s" in first and "body" in first:
        return read_plain_mocap(path)
    raise RecordingError(f"{path} is neither a Motive CSV export (first cell {FORMAT_MARK!r}) nor the plain "
                         f"layout (header {','.join(PLAIN_COLUMNS)}); its first line is "
                         f"{','.join(first)[:60]!r}")
