"""Registering a scan by ICP against the uncarved board, where no fiducials were placed.

The model is the top plane z = 0 over the board's rectangle and its four side faces below
it; the fit is point to plane (Chen and Medioni 1992). The top alone fixes only the height,
roll and pitch; in-plane translation and yaw come from the sides, so the scan must show
them: a scan that fixes some direction worse than ``max_icp_sd_mm`` (from the fit's own
information matrix) is refused. The carving is not in the model: points far from it (the
grooves) are dropped at each step by a robust threshold on each face's residuals. ICP is
local, so it starts from a coarse pose: the caller's, or else one read from the scan's
principal axes (the longest along the board's length, the thinnest up, the top where most
points lie). A plain board looks the same turned end for end, so of the two poses that fit
it the one nearer the scan's own axes is taken: without a coarse pose, the scan's x axis
must point within 90 degrees of the board's length.
"""

import numpy as np

from nets.errors import ScanError
from nets.recordings.scan_register import ScanLimits, ScanRegistration, apply_transform, checked_rigid_transform


def fit_board_icp(vertices_mm, length_mm: float, width_mm: float, *, initial_scan_to_board=None,
                  limits: ScanLimits = ScanLimits(), max_points: int = 20000, iterations: int = 60,
                  source: str = "the scan") -> ScanRegistration:
    """Register a scan to the uncarved board (top at z = 0, sides below its rectangle) by ICP.

    Parameters
    ----------
    vertices_mm : ndarray, shape (n, 3)
        The scan's points in its own frame (mm).
    length_mm, width_mm : float
        The board's rectangle, from the origin along x and y (mm).
    initial_scan_to_board : ndarray, shape (4, 4), optional
        A coarse pose to start from (within a few mm and degrees); default from the scan's
        principal axes (see the module's notes).
    limits : ScanLimits
    max_points : int
        At most this many of the scan's points are used (an even subsample).
    iterations : int
        Most Gauss-Newton steps.
    source : str
        What to call the scan in messages.

    Raises
    ------
    ScanError
        When the fit keeps too few points, leaves too large a residual, or cannot fix the
        scan in the board plane (no sides seen).
    """
    points = np.asarray(vertices_mm, dtype=float)
    points = points[:: max(1, int(np.ceil(len(points) / max_points)))]
    size = np.array([length_mm, width_mm])
    transform = (_principal_pose(points, size) if initial_scan_to_board is None
                 else checked_rigid_transform(initial_scan_to_board, "initial_scan_to_board", source))
    # Rotations are weighed by the displacement they cause at the board's half diagonal.
    lever_mm = 0.5 * float(np.hypot(*size))
    for _ in range(iterations):
        moved = apply_transform(transform, points)
        residual, normal, face = _box_residuals(moved, size, limits.side_margin_mm)
        kept = _inliers(residual, face)
        jacobian = np.hstack([np.cross(moved[kept], normal[kept]) / lever_mm, normal[kept]])
        information = jacobian.T @ jacobian
        step = np.linalg.lstsq(information, -jacobian.T @ residual[kept], rcond=None)[0]
        transform = _small_motion(step[:3] / lever_mm, step[3:]) @ transform
        if np.abs(step).max() < 1e-7:
            break
    moved = apply_transform(transform, points)
    residual, normal, face = _box_residuals(moved, size, limits.side_margin_mm)
    kept = _inliers(residual, face)
    rms = float(np.sqrt(np.mean(residual[kept] ** 2)))
    fraction = kept.mean()
    if fraction < limits.min_icp_inlier_fraction or rms > limits.max_icp_rms_mm:
        raise ScanError(f"{source}: ICP against the uncarved {length_mm:g} x {width_mm:g} mm board kept "
                        f"{fraction:.0%} of the points at an RMS of {rms:.3g} mm; it needs >= "
                        f"{limits.min_icp_inlier_fraction:.0%} at <= {limits.max_icp_rms_mm:g} mm (is the board's "
                        "size right, or is the scan too far from the coarse pose? give fiducials)")
    _check_outline(moved[kept & (face == 0)], size, limits, source)
    # Carving only removes wood: a fit that leaves the scan standing above the top took a
    # carved floor for the top.
    above = float(np.mean(moved[:, 2] > limits.above_top_mm))
    if above > limits.max_above_top_fraction:
        raise ScanError(f"{source}: after ICP {above:.1%} of the scan stands more than {limits.above_top_mm:g} mm above "
                        f"the board's top (at most {limits.max_above_top_fraction:.1%}): ICP took a carved floor for "
                        "the top. It needs most of the top uncarved; otherwise give fiducials")
    jacobian = np.hstack([np.cross(moved[kept], normal[kept]) / lever_mm, normal[kept]])
    eigenvalues, eigenvectors = np.linalg.eigh(jacobian.T @ jacobian)
    worst_sd = rms / np.sqrt(max(eigenvalues[0], 1e-300))
    if worst_sd > limits.max_icp_sd_mm:
        direction = ("a rotation" if np.abs(eigenvectors[:3, 0]).sum() > np.abs(eigenvectors[3:, 0]).sum()
                     else "a translation")
        raise ScanError(f"{source}: ICP cannot fix the scan on the board: {direction} is determined only to "
                        f"{worst_sd:.3g} mm (SD); it must be <= {limits.max_icp_sd_mm:g} mm. The top alone leaves "
                        "the position in the board plane free: the scan must show the board's sides, or give "
                        "fiducials")
    return ScanRegistration(transform, "icp", rms, int(kept.sum()))


def _check_outline(top_mm: np.ndarray, size: np.ndarray, limits: ScanLimits, source: str) -> None:
    """Refuse a fit whose top does not span the board: a wrong board size, or a partial scan."""
    if len(top_mm) == 0:
        raise ScanError(f"{source}: ICP found no point on the board's top")
    low, high = top_mm[:, :2].min(axis=0), top_mm[:, :2].max(axis=0)
    miss = float(max(np.abs(low).max(), np.abs(high - size).max()))
    if miss > limits.max_outline_mm:
        raise ScanError(f"{source}: after ICP the scan's top spans x {low[0]:.1f} to {high[0]:.1f} mm and y "
                        f"{low[1]:.1f} to {high[1]:.1f} mm, {miss:.3g} mm off the {size[0]:g} x {size[1]:g} mm board "
                        f"(at most {limits.max_outline_mm:g} mm); is the board's size right? ICP needs the whole top "
                        "in the scan; otherwise give fiducials")


def _small_motion(rotation_vector: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The rigid transform of a rotation vector (rad) and a translation (mm), by Rodrigues' formula."""
    angle = float(np.linalg.norm(rotation_vector))
    axis = rotation_vector / angle if angle > 0 else np.zeros(3)
    cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    transform = np.eye(4)
    transform[:3, :3] = np.eye(3) + np.sin(angle) * cross + (1 - np.cos(angle)) * cross @ cross
    transform[:3, 3] = translation
    return transform


def _box_residuals(points: np.ndarray, size: np.ndarray, side_margin_mm: float):
    """Signed distance of each point to the nearest face of the board, that face's normal, and which face.

    The faces are the top (z = 0 over the rectangle, index 0) and the four sides (below the
    top's edges: x = 0, x = L, y = 0, y = W), each with its outward normal; a point within
    ``side_margin_mm`` below the top goes to the top. Returns arrays of shape (n,), (n, 3)
    and (n,).
    """
    x, y, z = points.T
    clamped_x, clamped_y, below = np.clip(x, 0, size[0]), np.clip(y, 0, size[1]), np.minimum(z, 0.0)
    candidates = np.stack([
        np.column_stack([clamped_x, clamped_y, np.zeros_like(z)]),
        np.column_stack([np.zeros_like(x), clamped_y, below]),
        np.column_stack([np.full_like(x, size[0]), clamped_y, below]),
        np.column_stack([clamped_x, np.zeros_like(y), below]),
        np.column_stack([clamped_x, np.full_like(y, size[1]), below]),
    ])
    normals = np.array([[0, 0, 1.0], [-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0], [0, 1.0, 0]])
    distance = np.linalg.norm(points[None] - candidates, axis=2)
    distance[1:, z > -side_margin_mm] = np.inf
    nearest = np.argmin(distance, axis=0)
    rows = np.arange(len(points))
    normal = normals[nearest]
    residual = np.einsum("ij,ij->i", points - candidates[nearest, rows], normal)
    return residual, normal, nearest


def _inliers(residual: np.ndarray, face: np.ndarray) -> np.ndarray:
    """Points on the uncarved board: within 3 robust SDs of their face's median residual.

    Each face is judged on its own: from a coarse pose the top settles within a few steps,
    and a threshold shared with it would drop the sides, still millimetres off, whose
    points alone can move the scan in the board plane. The grooves lie beyond the top's.
    """
    kept = np.zeros(len(residual), dtype=bool)
    for index in np.unique(face):
        on_face = face == index
        values = residual[on_face]
        centre = np.median(values)
        robust_sd = 1.4826 * np.median(np.abs(values - centre))
        kept[on_face] = np.abs(values - centre) <= max(3.0 * robust_sd, 1e-3)
    return kept


def _principal_pose(points: np.ndarray, size: np.ndarray) -> np.ndarray:
    """A coarse scan-to-board pose from the scan's principal axes (see the module's notes)."""
    centre = points.mean(axis=0)
    _, vectors = np.linalg.eigh(np.cov((points - centre).T))
    length_axis, normal = vectors[:, 2], vectors[:, 0]
    height = (points - centre) @ normal
    # The top holds most of the points and the sides (or the grooves) lie below it.
    if np.median(height) < np.mean(height):
        normal = -normal
    if length_axis[0] < 0:
        length_axis = -length_axis
    rotation = np.vstack([length_axis, np.cross(normal, length_axis), normal])
    top = np.median((points - centre) @ normal)
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = np.array([size[0] / 2, size[1] / 2, -top]) - rotation @ centre
    return transform
