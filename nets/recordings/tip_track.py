"""The gouge's tip and shaft in the board frame over a recording, gaps bridged and noise smoothed.

Marker noise reaches the tip through the body's orientation, magnified by the tip's
distance from the markers (about 0.4 mm at 180 mm for markers tracked to 0.2 mm); speed,
a derivative, amplifies it further. Each span of tracked samples is therefore smoothed by a
Savitzky-Golay filter (a local quadratic fit, which keeps the shape of a ramp or a bend that
a moving average would round off), over a short window for positions and the shaft and a
longer one for speed. A dropped frame, or a short run of them, is bridged by linear
interpolation before smoothing; a longer gap stays a gap.
"""

from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from nets.errors import RecordingError
from nets.recordings.board_frame import ClampedBoard
from nets.recordings.tool_geometry import ToolGeometry
from nets.recordings.tracks import PoseTrack

_POLYORDER = 2
_MIN_WINDOW = 5


@dataclass(frozen=True)
class Smoothing:
    """How the tracked tip is bridged and smoothed.

    Parameters
    ----------
    position_window_s : float
        Savitzky-Golay window for the tip's position and the shaft (s).
    speed_window_s : float
        Window of the derivative that gives the tip's speed (s).
    max_gap_s : float
        The longest run of dropped frames bridged by interpolation (s).
    """

    position_window_s: float = 0.2
    speed_window_s: float = 0.25
    max_gap_s: float = 0.1

    def __post_init__(self):
        for name in ("position_window_s", "speed_window_s", "max_gap_s"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise RecordingError(f"smoothing {name} is {value!r}; it must be >= 0 s")

    def samples(self, window_s: float, rate_hz: float) -> int:
        """A window in samples: odd, and at least the filter's minimum of five."""
        count = int(round(window_s * rate_hz))
        return max(_MIN_WINDOW, count + 1 - count % 2)


@dataclass(frozen=True, eq=False)
class TipTrack:
    """The tip, the shaft and the tip's speed in the board frame at every sample.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        The capture system's clock (s).
    tip_mm : ndarray, shape (n, 3)
        The edge's middle in the board frame (mm); NaN in a gap.
    shaft : ndarray, shape (n, 3)
        Unit vector from the edge towards the handle, in the board frame.
    speed_mm_s : ndarray, shape (n,)
        The tip's speed in the board plane (mm/s).
    """

    time_s: np.ndarray
    tip_mm: np.ndarray
    shaft: np.ndarray
    speed_mm_s: np.ndarray

    @property
    def tracked(self) -> np.ndarray:
        return np.isfinite(self.tip_mm[:, 0])

    @property
    def depth_mm(self) -> np.ndarray:
        """How far the tip is below the board's top surface (mm; negative above it)."""
        return -self.tip_mm[:, 2]


def track_tip(time_s: np.ndarray, rate_hz: float, tool_track: PoseTrack, tool: ToolGeometry,
              board: ClampedBoard, smoothing: Smoothing = Smoothing()) -> TipTrack:
    """The tip track of a recording.

    Parameters
    ----------
    time_s : ndarray, shape (n,)
        The recording's sample times (s).
    rate_hz : float
        Its frame rate.
    tool_track : PoseTrack
        The tool's rigid body.
    tool : ToolGeometry
        Where its edge is and which way its shaft runs.
    board : ClampedBoard
        The board frame in the capture volume.
    smoothing : Smoothing

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation
    >>> t = np.arange(60) / 120.0
    >>> body = np.column_stack([20.0 * t, np.zeros(60), np.full(60, 181.0)])
    >>> track = PoseTrack("Tool", body, np.tile([0.0, 0.0, 0.0, 1.0], (60, 1)))
    >>> board = ClampedBoard(Rotation.identity(), np.zeros(3))
    >>> tip = track_tip(t, 120.0, track, ToolGeometry((0.0, 0.0, -180.0)), board)
    >>> round(float(tip.depth_mm[30]), 6), round(float(tip.speed_mm_s[30]), 6)
    (-1.0, 20.0)
    """
    tip_volume, shaft_volume = tool.in_volume(tool_track)
    max_gap = int(round(smoothing.max_gap_s * rate_hz))
    tip = _bridged(board.to_board(tip_volume), max_gap)
    shaft = _bridged(board.directions_to_board(shaft_volume), max_gap)
    position_window = smoothing.samples(smoothing.position_window_s, rate_hz)
    speed_window = smoothing.samples(smoothing.speed_window_s, rate_hz)
    smooth_tip, smooth_shaft, speed = np.full_like(tip, np.nan), np.full_like(shaft, np.nan), np.full(len(tip), np.nan)
    for start, stop in _spans(np.isfinite(tip[:, 0])):
        smooth_tip[start:stop] = _savgol(tip[start:stop], position_window, 0, rate_hz)
        smooth_shaft[start:stop] = _savgol(shaft[start:stop], position_window, 0, rate_hz)
        velocity = _savgol(tip[start:stop, :2], speed_window, 1, rate_hz)
        speed[start:stop] = np.hypot(velocity[:, 0], velocity[:, 1])
    smooth_shaft /= np.linalg.norm(smooth_shaft, axis=1, keepdims=True)
    return TipTrack(time_s, smooth_tip, smooth_shaft, speed)


def _bridged(values: np.ndarray, max_gap: int) -> np.ndarray:
    """Values, shape (n, k), with each interior run of at most ``max_gap`` NaN rows interpolated."""
    out = values.copy()
    missing = ~np.isfinite(values[:, 0])
    for start, stop in _spans(missing):
        if start > 0 and stop < len(values) and stop - start <= max_gap:
            weight = (np.arange(start, stop) - (start - 1))[:, None] / (stop - start + 1)
            out[start:stop] = (1.0 - weight) * values[start - 1] + weight * values[stop]
    return out


def _spans(mask: np.ndarray) -> list[tuple[int, int]]:
    """The ``(start, stop)`` of each run of True in a bool array of shape (n,)."""
    edges = np.diff(np.r_[0, mask.astype(np.int8), 0])
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def _savgol(values: np.ndarray, window: int, derivative: int, rate_hz: float) -> np.ndarray:
    """A Savitzky-Golay smoothing (or derivative) of rows, shrinking the window to a short span."""
    n = values.shape[0]
    window = min(window, n if n % 2 else n - 1)
    if window < _MIN_WINDOW:
        return np.gradient(values, 1.0 / rate_hz, axis=0) if derivative and n > 1 else (
            np.zeros_like(values) if derivative else values.copy())
    return savgol_filter(values, window, _POLYORDER, deriv=derivative, delta=1.0 / rate_hz, axis=0, mode="interp")
