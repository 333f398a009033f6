"""Simulated optical tracking: noisy markers, a rigid-body solver, dropped frames, stray reflections.

A capture system does not see poses; it sees markers. Each marker of a rigid body is found
with a little noise (``position_sd_mm``, the paper's 0.2 mm for
:class:`nets.workshop.measurement.MotionCapture`), and the body's pose is the rigid fit of its
marker template to them (Kabsch's least squares, as Motive's solver does). The pose noise
then follows from the markers' layout, as it does on a real tool: the farther the markers
spread, the steadier the orientation. Frames where the cameras lose a body come in bursts;
a stray reflection shows up now and then as an unlabelled marker.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

#: Markers on the gouge's handle (mm, in the tool body's frame, centroid at the origin):
#: a tree about 100 mm across, the paper's marker baseline.
TOOL_MARKERS_MM = np.array([[50.0, 0.0, 10.0], [-25.0, 43.3, -10.0], [-25.0, -43.3, 15.0], [0.0, 0.0, -15.0]])
#: Markers on the board's clamp plate (mm, in the board body's frame, centroid at the origin).
BOARD_MARKERS_MM = np.array([[-120.0, 0.0, -70.0], [120.0, 0.0, -70.0], [120.0, 0.0, 70.0], [-100.0, 0.0, 60.0],
                             [-20.0, 0.0, 10.0]])
BOARD_MARKERS_MM = BOARD_MARKERS_MM - BOARD_MARKERS_MM.mean(axis=0)


@dataclass(frozen=True, eq=False)
class TrackedBody:
    """A rigid body as the capture system reports it.

    Attributes
    ----------
    position_mm : ndarray, shape (n, 3)
    quaternion_xyzw : ndarray, shape (n, 4)
        NaN where the body was lost.
    markers_mm : ndarray, shape (n, k, 3)
        The noisy markers it was fitted to, NaN where lost.
    """

    position_mm: np.ndarray
    quaternion_xyzw: np.ndarray
    markers_mm: np.ndarray


def track_body(rotation: Rotation, position_mm: np.ndarray, template_mm: np.ndarray, position_sd_mm: float,
               lost: np.ndarray, rng: np.random.Generator) -> TrackedBody:
    """What the capture system reports for a body at the given true poses.

    Parameters
    ----------
    rotation : Rotation
        True body-to-volume rotations, n of them.
    position_mm : ndarray, shape (n, 3)
        True body origins (mm).
    template_mm : ndarray, shape (k, 3)
        The body's markers in its frame, centroid at the origin (mm).
    position_sd_mm : float
        Noise of each marker coordinate (mm).
    lost : ndarray of bool, shape (n,)
        Frames where the cameras lost the body.
    rng : numpy.random.Generator

    Examples
    --------
    >>> truth = Rotation.from_rotvec([[0.0, 0.0, 0.3]] * 2)
    >>> lost = np.array([False, True])
    >>> body = track_body(truth, np.zeros((2, 3)), TOOL_MARKERS_MM, 0.0, lost, np.random.default_rng(0))
    >>> np.allclose(body.quaternion_xyzw[0], truth[0].as_quat()), bool(np.isnan(body.position_mm[1]).all())
    (True, True)
    """
    seen = np.einsum("nij,kj->nki", rotation.as_matrix(), template_mm) + position_mm[:, None, :]
    seen = seen + rng.normal(0.0, position_sd_mm, seen.shape)
    fitted_rotation, fitted_position = _rigid_fit(template_mm, seen)
    quaternion = fitted_rotation.as_quat()
    # Keep the sign of the quaternion continuous, as an exporter's solver does frame to frame.
    flip = np.sum(quaternion * rotation.as_quat(), axis=1) < 0
    quaternion[flip] *= -1.0
    fitted_position[lost] = np.nan
    quaternion[lost] = np.nan
    seen[lost] = np.nan
    return TrackedBody(fitted_position, quaternion, seen)


def lost_frames(n: int, rng: np.random.Generator, rate_per_s: float, rate_hz: float,
                longest: int = 8) -> np.ndarray:
    """Frames lost in short bursts (1 to ``longest`` frames), about ``rate_per_s`` bursts a second."""
    lost = np.zeros(n, dtype=bool)
    for start in np.flatnonzero(rng.random(n) < rate_per_s / rate_hz):
        lost[start:start + rng.integers(1, longest + 1)] = True
    return lost


def stray_marker(n: int, rng: np.random.Generator, near_mm: np.ndarray, visible_fraction: float = 0.3) -> np.ndarray:
    """An unlabelled marker: a reflection near ``near_mm`` seen in a fraction of the frames, shape (n, 3)."""
    position = near_mm + rng.normal(0.0, 0.5, (n, 3))
    position[rng.random(n) > visible_fraction] = np.nan
    return position


def _rigid_fit(template: np.ndarray, seen: np.ndarray) -> tuple[Rotation, np.ndarray]:
    """The least-squares rigid pose of a centred template onto each frame's markers (Kabsch)."""
    centroid = seen.mean(axis=1)
    covariance = np.einsum("nki,kj->nij", seen - centroid[:, None, :], template)
    u, _, vt = np.linalg.svd(covariance)
    sign = np.sign(np.linalg.det(u @ vt))
    u[:, :, 2] *= sign[:, None]
    return Rotation.from_matrix(u @ vt), centroid


def tip_noise_covariance(template_mm: np.ndarray, tip_mm, position_sd_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """The covariance of a tracked tip, and of the body's rotation, from the marker layout.

    To first order, a rigid fit to ``k`` markers with independent noise ``sd`` per coordinate
    has a position error of covariance ``sd^2 / k I`` and a rotation error (a small rotation
    vector, rad) of covariance ``sd^2 J^-1``, with ``J = sum(|m|^2 I - m m^T)`` the layout's
    inertia; a tip at ``p`` then moves by ``dtheta x p`` on top of the position error.

    Returns
    -------
    tip : ndarray, shape (3, 3)
        Covariance of the tip in the body's frame (mm^2).
    rotation : ndarray, shape (3, 3)
        Covariance of the rotation vector in the body's frame (rad^2).

    Examples
    --------
    >>> tip, rotation = tip_noise_covariance(TOOL_MARKERS_MM, (0.0, 0.0, -185.0), 0.2)
    >>> round(float(np.sqrt(tip[2, 2])), 3)   # along the shaft: the position error alone
    0.1
    """
    template = np.asarray(template_mm, dtype=float)
    inertia = sum(m @ m * np.eye(3) - np.outer(m, m) for m in template)
    rotation = position_sd_mm**2 * np.linalg.inv(inertia)
    p = np.asarray(tip_mm, dtype=float)
    cross = np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
    return position_sd_mm**2 / template.shape[0] * np.eye(3) + cross @ rotation @ cross.T, rotation
