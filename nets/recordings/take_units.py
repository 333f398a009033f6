"""A take's stated length unit checked against how near the tool comes to the board.

Motive converts positions to mm by the take's ``Length Units``; a take of millimetres marked
``Centimeters`` has every distance ten times too long, its marker noise too, and the board's
noise then reads as the board moving. ``Meters`` is caught by the capture volume's reach
(:data:`~nets.recordings.motive.MAX_REACH_MM`); ``Centimeters`` is not, but the tool gives it
away: to cut, its tip must touch the board's top, so the tool body's origin must come within
``|tip| + r + REACH_MARGIN_MM`` of the board body's origin at some sample, where ``r`` is the
farthest corner of the board's top from that origin and the margin (50 mm) covers the depth of
a cut and the tracking's noise many times over. A take that never comes that near, but would
read as millimetres, is refused naming its stated unit.
"""

import numpy as np

from nets.errors import RecordingError
from nets.recordings.board_frame import BoardFrame
from nets.recordings.tracks import MocapRecording

REACH_MARGIN_MM = 50.0


def check_take_units(recording: MocapRecording, tool_body: str, board_body: str, tip_mm, frame: BoardFrame,
                     board_length_mm: float, board_width_mm: float) -> None:
    """Refuse a take whose tool never comes near enough to cut the board, where its stated unit explains why.

    A take that keeps the tool too far for another reason is let be: the cut detection then
    finds no cut and says what to check.

    Parameters
    ----------
    recording : MocapRecording
    tool_body, board_body : str
        The rigid bodies' names.
    tip_mm : array_like, shape (3,)
        The tip in the tool body's frame (mm).
    frame : BoardFrame
        The board frame in the board body's frame.
    board_length_mm, board_width_mm : float
        The board's top (mm).
    """
    units = recording.length_units
    if units is None or units.mm <= 1.0:
        return
    tool, board = recording.body(tool_body), recording.body(board_body)
    both = tool.tracked & board.tracked
    if not both.any():
        return
    nearest = float(np.linalg.norm(tool.position_mm[both] - board.position_mm[both], axis=1).min())
    corners = np.array([[0.0, 0.0, 0.0], [board_length_mm, 0.0, 0.0], [0.0, board_width_mm, 0.0],
                        [board_length_mm, board_width_mm, 0.0]])
    farthest = float(np.linalg.norm(np.asarray(frame.origin_mm) + corners @ frame.rotation.T, axis=1).max())
    tip = float(np.linalg.norm(tip_mm))
    reach = tip + farthest + REACH_MARGIN_MM
    if nearest <= reach or nearest / units.mm > reach:
        return
    source = recording.source
    raise RecordingError(f"the tool's rigid body ({tool_body!r}) comes no nearer than {nearest:.4g} mm to the board's "
                         f"({board_body!r}) in {source}, but a tip {tip:.4g} mm from it cuts the {board_length_mm:g} x "
                         f"{board_width_mm:g} mm board only within {reach:.4g} mm: {source} states Length Units "
                         f"{units.name}, and read as millimetres the nearest is {nearest / units.mm:.4g} mm, so its "
                         f"positions look like millimetres marked {units.name}: export it again with the Length Units "
                         "it was captured in (e.g. Millimeters)")
