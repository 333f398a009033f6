"""Tool-tip calibration from a pivot recording, by linear least squares.

With the edge held in a small divot and the handle swung about it, the tip stays at one
point ``p_pivot`` of the capture volume while the body turns. At every sample ``i`` the
body's pose ``(R_i, t_i)`` then satisfies

    R_i p_tip + t_i = p_pivot

for the tip ``p_tip`` in the body's frame: three linear equations per sample in the six
unknowns, ``[R_i  -I] [p_tip; p_pivot] = -t_i``, solved in the least-squares sense. The
residual of each sample is how far its tip lies from the pivot: it measures how still the
edge was held and how well the markers were tracked.

Rotation about one axis only leaves the tip's position along that axis unknown. Removing
the mean equation leaves ``(R_i - R_mean) p_tip = -(t_i - t_mean)``; for small turns
``(R_i - R_mean) v`` is ``(w_i - w_mean) x v`` (``w`` the rotation vector), so the smallest
singular value over the root of the sample count is the RMS rotation (rad) about the axes
square to the direction ``v`` along which the tip is least fixed. A recording where that
spread is under ``min_rotation_deg`` is refused.

A tip more than ``MAX_TIP_MM`` (600 mm) from the body's origin is refused too: a long-handled
carving gouge is under 600 mm overall, and its markers sit on the handle. A recording of
millimetres whose header says centimetres puts the tip, and its residual, ten times too far,
and that refusal names the stated unit rather than blame a slipping edge.
"""

from dataclasses import dataclass

import numpy as np

from nets.errors import RecordingError
from nets.recordings.tracks import LengthUnits, PoseTrack

DEFAULT_MIN_ROTATION_DEG = 10.0
DEFAULT_MAX_RESIDUAL_MM = 1.5
MAX_TIP_MM = 600.0
MIN_SAMPLES = 10


@dataclass(frozen=True)
class PivotCalibration:
    """The outcome of a pivot calibration.

    Attributes
    ----------
    tip_mm : ndarray, shape (3,)
        The tip in the tool body's frame (mm).
    pivot_mm : ndarray, shape (3,)
        The divot in the capture volume (mm).
    residual_rms_mm, residual_max_mm : float
        RMS and largest distance of a sample's tip from the pivot (mm).
    rotation_spread_deg : float
        RMS rotation that fixes the tip along its least-fixed direction (deg); see the
        module's notes.
    n_samples : int
        Tracked samples used.
    """

    tip_mm: np.ndarray
    pivot_mm: np.ndarray
    residual_rms_mm: float
    residual_max_mm: float
    rotation_spread_deg: float
    n_samples: int


def calibrate_pivot(track: PoseTrack, min_rotation_deg: float = DEFAULT_MIN_ROTATION_DEG,
                    max_residual_mm: float = DEFAULT_MAX_RESIDUAL_MM,
                    source: str = "the pivot recording", length_units: LengthUnits | None = None) -> PivotCalibration:
    """The tip of a tool from a recording of it pivoting about its tip.

    Parameters
    ----------
    track : PoseTrack
        The tool's rigid body while pivoting; dropped samples are skipped.
    min_rotation_deg : float
        The least RMS rotation about any direction that fixes the tip (deg).
    max_residual_mm : float
        The largest RMS residual accepted (mm): a larger one means the edge slid in its
        divot, or the body was tracked badly.
    source : str
        The recording, for refusals.
    length_units : LengthUnits, optional
        The unit the recording stated its positions in, for the refusal of a tip too far.

    Raises
    ------
    RecordingError
        With fewer than ten tracked samples, too little rotation, a tip more than
        ``MAX_TIP_MM`` from the body's origin, or too large a residual.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation
    >>> turns = Rotation.from_rotvec(np.deg2rad(30) * np.random.default_rng(0).uniform(-1, 1, (50, 3)))
    >>> tip, pivot = np.array([3.0, -2.0, -180.0]), np.array([500.0, 20.0, 100.0])
    >>> track = PoseTrack("Tool", pivot - turns.apply(tip), turns.as_quat())
    >>> calibration = calibrate_pivot(track)
    >>> calibration.tip_mm.round(6).tolist(), calibration.residual_rms_mm < 1e-9
    ([3.0, -2.0, -180.0], True)
    """
    rows = np.flatnonzero(track.tracked)
    if rows.size < MIN_SAMPLES:
        raise RecordingError(f"{source} has {rows.size} tracked sample(s) of rigid body {track.name!r}; a pivot "
                             f"calibration needs at least {MIN_SAMPLES}")
    rotation = track.rotation(rows).as_matrix()
    position = track.position_mm[rows]
    centred = rotation - rotation.mean(axis=0)
    _, singular, directions = np.linalg.svd(centred.reshape(-1, 3), full_matrices=False)
    spread_deg = float(np.rad2deg(singular[-1] / np.sqrt(rows.size)))
    if spread_deg < min_rotation_deg:
        weakest = ", ".join(f"{v:.2f}" for v in directions[-1])
        raise RecordingError(f"{source} turns the tool by only {spread_deg:.2f} deg (RMS) in the way that fixes the "
                             f"tip along the body's direction ({weakest}); a pivot calibration needs >= "
                             f"{min_rotation_deg:g} deg: swing the handle about the held tip in two directions, "
                             "not one")
    n = rows.size
    system = np.concatenate([rotation, -np.broadcast_to(np.eye(3), (n, 3, 3))], axis=2).reshape(3 * n, 6)
    solution, *_ = np.linalg.lstsq(system, -position.reshape(-1), rcond=None)
    tip, pivot = solution[:3], solution[3:]
    residual = np.linalg.norm(np.einsum("nij,j->ni", rotation, tip) + position - pivot, axis=1)
    rms = float(np.sqrt(np.mean(residual**2)))
    _check_tip_distance(float(np.linalg.norm(tip)), rms, source, length_units)
    if rms > max_residual_mm:
        raise RecordingError(f"the pivot calibration from {source} leaves an RMS residual of {rms:.3g} mm; it must be "
                             f"<= {max_residual_mm:g} mm: hold the edge still in its divot while swinging the handle")
    return PivotCalibration(tip, pivot, rms, float(residual.max()), spread_deg, n)


def _check_tip_distance(distance_mm: float, rms_mm: float, source: str, units: LengthUnits | None) -> None:
    if distance_mm <= MAX_TIP_MM:
        return
    far = (f"the pivot calibration from {source} puts the tip {distance_mm:.4g} mm from the tool body's origin (RMS "
           f"residual {rms_mm:.2f} mm); a carving tool's edge lies at most {MAX_TIP_MM:g} mm from the markers on "
           "its handle")
    if units is not None and units.mm > 1.0 and distance_mm / units.mm <= MAX_TIP_MM:
        raise RecordingError(f"{far}: {source} states Length Units {units.name}, and read as millimetres the tip is "
                             f"{distance_mm / units.mm:.4g} mm away with a residual of {rms_mm / units.mm:.3g} mm, so "
                             f"its positions look like millimetres marked {units.name}: export it again with the "
                             "Length Units it was captured in (e.g. Millimeters)")
    raise RecordingError(f"{far}: hold the edge still in its divot while swinging the handle about it")
