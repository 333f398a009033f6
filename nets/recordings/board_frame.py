"""Where the board frame sits on the board's rigid body, and the board's pose in a recording.

The board frame is DESIGN.md's: origin at one corner of the top surface, x along the
board's length, y across it, z up out of the surface. A capture system tracks a rigid body
of markers fixed to the board, whose own frame is wherever the system put it (Motive: at the
markers' centroid, axes parallel to the capture volume's when the body was defined, y up).
:class:`BoardFrame` says how to get from one to the other: which of the body's axes are the
board's x, y and z, and where the corner is in the body's frame.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from nets.errors import RecordingError
from nets.recordings.tracks import PoseTrack

_AXES = {"x": 0, "y": 1, "z": 2}


def axis_vector(text: str, what: str) -> np.ndarray:
    """A body axis named like ``"x"`` or ``"-z"`` as a unit vector, shape (3,).

    Examples
    --------
    >>> axis_vector("-z", "shaft axis").tolist()
    [-0.0, -0.0, -1.0]
    """
    name = text.strip().lower()
    sign = -1.0 if name.startswith("-") else 1.0
    name = name.lstrip("+-")
    if name not in _AXES:
        raise RecordingError(f"{what} {text!r} is not an axis; write x, y or z, with a sign for the negative "
                             "direction (e.g. -z)")
    vector = np.zeros(3)
    vector[_AXES[name]] = 1.0
    return sign * vector


@dataclass(frozen=True)
class BoardFrame:
    """The board frame in the frame of the board's rigid body.

    Parameters
    ----------
    axes : str
        The body axes that are the board's x, y and z, comma separated, e.g. ``"x,-z,y"``
        for a Motive body defined while the board lay flat in a y-up volume (board up =
        body y, board across = body -z). They must form a right-handed frame. Default
        ``"x,y,z"``: the body's axes are the board's.
    origin_mm : tuple of float
        The board's corner (the board frame's origin) in the body's frame (mm). Touching it
        with the calibrated tool tip and reading the tip in the body's frame gives it.

    Examples
    --------
    >>> frame = BoardFrame(axes="x,-z,y", origin_mm=(-150.0, 0.0, 100.0))
    >>> frame.from_body(np.array([[-150.0, 5.0, 90.0]])).round(6).tolist()
    [[0.0, 10.0, 5.0]]
    """

    axes: str = "x,y,z"
    origin_mm: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        parts = self.axes.split(",")
        if len(parts) != 3:
            raise RecordingError(f"board axes {self.axes!r} must name three body axes, for the board's x, y "
                                 "and z, e.g. 'x,-z,y'")
        rotation = np.column_stack([axis_vector(part, "board axis") for part in parts])
        if not np.isclose(np.linalg.det(rotation), 1.0):
            raise RecordingError(f"board axes {self.axes!r} do not form a right-handed frame (board x cross "
                                 "board y must be board z); flip the sign of one of them")
        origin = np.asarray(self.origin_mm, dtype=float)
        if origin.shape != (3,) or not np.isfinite(origin).all():
            raise RecordingError(f"board origin_mm is {self.origin_mm!r}; it must be three finite numbers (mm)")
        object.__setattr__(self, "origin_mm", tuple(float(v) for v in origin))

    @property
    def rotation(self) -> np.ndarray:
        """Columns: the board's x, y, z axes in the body's frame, shape (3, 3)."""
        return np.column_stack([axis_vector(part, "board axis") for part in self.axes.split(",")])

    def from_body(self, points_mm: np.ndarray) -> np.ndarray:
        """Points in the body's frame, shape (n, 3), in the board frame (mm)."""
        return (np.asarray(points_mm) - np.asarray(self.origin_mm)) @ self.rotation

    def pose_in_volume(self, body_rotation: Rotation, body_position_mm: np.ndarray) -> tuple[Rotation, np.ndarray]:
        """The board frame's rotation and origin in the capture volume, from the body's pose."""
        rotation = body_rotation * Rotation.from_matrix(self.rotation)
        return rotation, body_position_mm + body_rotation.apply(np.asarray(self.origin_mm))


@dataclass(frozen=True)
class ClampedBoard:
    """The pose of a board that stayed put: the mean of its tracked poses.

    A clamped board does not move; averaging its poses over the recording cancels their
    tracking noise, which would otherwise add to every tip position.

    Parameters
    ----------
    rotation : scipy.spatial.transform.Rotation
        Board-frame-to-volume rotation.
    origin_mm : ndarray, shape (3,)
        The board frame's origin in the volume (mm).
    """

    rotation: Rotation
    origin_mm: np.ndarray

    @classmethod
    def from_track(cls, track: PoseTrack, frame: BoardFrame, max_shift_mm: float = 2.0,
                   max_turn_deg: float = 1.0, source: str = "the recording",
                   tool: PoseTrack | None = None) -> "ClampedBoard":
        """The board's mean pose; refused when the board moved while it was recorded.

        Parameters
        ----------
        track : PoseTrack
            The board's rigid body.
        frame : BoardFrame
        max_shift_mm, max_turn_deg : float
            How far the body's origin and orientation may stray from their means (tracking
            noise is a few tenths of a mm and hundredths of a degree).
        source : str
            The recording, for refusals.
        tool : PoseTrack, optional
            The tool's rigid body. Where the board moved but the tool stayed within those
            limits, the two bodies' names are swapped (a clamped board does not move, a tool
            in a carver's hand does), and the refusal says so rather than blame the clamp.
        """
        rows = np.flatnonzero(track.tracked)
        if rows.size == 0:
            raise RecordingError(f"the board's rigid body {track.name!r} is never tracked in {source}")
        mean_rotation, mean_position, strays = _strays(track, rows)
        for (name, unit, limit), value in zip((("moved", "mm", max_shift_mm), ("turned", "deg", max_turn_deg)), strays):
            if value.max() > limit:
                i = int(rows[np.argmax(value)])
                moved = (f"the board ({track.name!r}) {name} by {value.max():.3g} {unit} from its mean pose at sample "
                         f"{i} of {source}")
                still = _still(tool, max_shift_mm, max_turn_deg)
                if still is not None:
                    raise RecordingError(f"{moved}, while the tool ({tool.name!r}) stayed within {still[0]:.3g} mm and "
                                         f"{still[1]:.3g} deg of its own; a clamped board stays put and a tool in the "
                                         "hand moves, so the two rigid bodies look swapped: give the tool's as "
                                         f"tool_body (--tool-body {track.name}) and the board's as board_body "
                                         f"(--board-body {tool.name})")
                raise RecordingError(f"{moved}; it must stay within {limit:g} {unit}: clamp the board while carving")
        rotation, origin = frame.pose_in_volume(mean_rotation, mean_position)
        return cls(rotation, origin)

    def to_board(self, points_mm: np.ndarray) -> np.ndarray:
        """Points in the capture volume, shape (n, 3), in the board frame (mm)."""
        return self.rotation.inv().apply(np.asarray(points_mm) - self.origin_mm)

    def directions_to_board(self, vectors: np.ndarray) -> np.ndarray:
        """Directions in the capture volume, shape (n, 3), in the board frame."""
        return self.rotation.inv().apply(vectors)


def _strays(track: PoseTrack, rows: np.ndarray) -> tuple[Rotation, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """A body's mean pose over ``rows``, and how far each row's origin (mm) and orientation (deg) stray from it."""
    rotations = track.rotation(rows)
    mean_rotation = rotations.mean()
    mean_position = track.position_mm[rows].mean(axis=0)
    shift = np.linalg.norm(track.position_mm[rows] - mean_position, axis=1)
    turn = np.rad2deg((mean_rotation.inv() * rotations).magnitude())
    return mean_rotation, mean_position, (shift, turn)


def _still(track: PoseTrack | None, max_shift_mm: float, max_turn_deg: float) -> tuple[float, float] | None:
    """The largest stray (mm, deg) of a tracked body that stayed within both limits, else None."""
    if track is None or not track.tracked.any():
        return None
    _, _, (shift, turn) = _strays(track, np.flatnonzero(track.tracked))
    if shift.max() > max_shift_mm or turn.max() > max_turn_deg:
        return None
    return float(shift.max()), float(turn.max())
