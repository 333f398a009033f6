"""A laid stroke (one gouge stroke of a pass, frame by frame) and the depths its band asks for.

Both the straight runs of ``targets.layout`` and the form-following strokes of
``targets.form_strokes`` are made of these.
"""

from dataclasses import dataclass

import numpy as np

from robot_model.gouge import DEFAULT_GOUGE, Gouge
from targets.carving import Stroke
from targets.errors import TargetError


@dataclass(frozen=True)
class LaidStroke:
    """One stroke of a pass, its frames as arrays of shape (n_frames,).

    Attributes
    ----------
    name : str
        ``p{pass}-c{number}``, as plans name cuts.
    pass_index : int
    heading_deg, grain_angle_deg : float or ndarray
        Direction of travel from the board's x axis, and its angle to the grain (<= 90): one
        number for a straight stroke, or shape (n_frames,) for one that follows the form
        (:attr:`headings_deg` and :attr:`grain_angles_deg` are arrays either way).
    x_mm, y_mm, s_mm : ndarray
        Frame positions, and arc length along the path from the start of the stroke (frames sit
        mid-way in segments of ``frame_spacing_mm``).
    surface_mm : ndarray
        Depth of the surface the cut meets at each frame (removed by earlier passes).
    depth_mm : ndarray
        Depth below the board's top the edge must reach (absolute, not below the surface).
    limit_depth_mm : ndarray
        Deepest the edge may go without the gouge cutting below the target anywhere in its band.
    width_mm : ndarray
        Width of the groove that ``depth_mm`` makes at the board's top: the gouge's chord.
    end_depths_mm : ndarray, shape (2,)
        The depth asked for at the stroke's start and end (s = 0 and its length), where the
        tool enters and leaves.
    """

    name: str
    pass_index: int
    heading_deg: float | np.ndarray
    grain_angle_deg: float | np.ndarray
    x_mm: np.ndarray
    y_mm: np.ndarray
    s_mm: np.ndarray
    surface_mm: np.ndarray
    depth_mm: np.ndarray
    limit_depth_mm: np.ndarray
    width_mm: np.ndarray
    end_depths_mm: np.ndarray

    def __post_init__(self):
        n = np.shape(self.s_mm)
        for key in ("heading_deg", "grain_angle_deg"):
            shape = np.shape(getattr(self, key))
            if shape not in ((), n):
                raise TargetError(f"{key} of stroke {self.name!r} has shape {shape}; it must be one number or "
                                  f"one per frame, shape {n}")

    @property
    def target_length_mm(self) -> float:
        return float(self.s_mm[-1] + self.s_mm[0])

    @property
    def cut_depth_mm(self) -> np.ndarray:
        """Depth of the edge below the surface it meets, at each frame."""
        return np.maximum(self.depth_mm - self.surface_mm, 0.0)

    @property
    def headings_deg(self) -> np.ndarray:
        """The heading at each frame, shape (n_frames,)."""
        return np.broadcast_to(np.asarray(self.heading_deg, float), self.s_mm.shape)

    @property
    def grain_angles_deg(self) -> np.ndarray:
        """The grain angle at each frame, shape (n_frames,)."""
        return np.broadcast_to(np.asarray(self.grain_angle_deg, float), self.s_mm.shape)

    def carving_stroke(self, gouge: Gouge = DEFAULT_GOUGE) -> Stroke:
        """The stroke as the ideal gouge sweeps it: from its start, through its frames, to its end,
        the ends reached along the first and the last frame's own heading."""
        half = self.s_mm[0]
        first, last = np.deg2rad(self.headings_deg[[0, -1]])
        x = np.r_[self.x_mm[0] - half * np.cos(first), self.x_mm, self.x_mm[-1] + half * np.cos(last)]
        y = np.r_[self.y_mm[0] - half * np.sin(first), self.y_mm, self.y_mm[-1] + half * np.sin(last)]
        depth = np.r_[self.end_depths_mm[0], self.depth_mm, self.end_depths_mm[1]]
        return Stroke.of_gouge(x, y, depth, gouge, self.name)


def band_depths(target, current, floor, x, y, heading, band, gouge, settings):
    """Per frame: the edge depth that reaches every pixel of its band, and the deepest without overcut.

    ``x``, ``y`` (mm) are of shape (n,); ``heading`` (rad) is one number or of shape (n,), the
    stroke's direction at each frame; ``band`` (mm) is the band's width.
    The pixels on the line across the stroke at each frame are visited; each pixel counts at
    its own centre's distance from the stroke, so that the gouge's round section is measured
    against the pixel exactly. ``needed`` runs over the band (half a line spacing either side),
    ``limit`` over the whole reach of the gouge. Between frames the depth varies linearly.
    """
    p = target.pixel_mm
    reach = gouge.radius_mm
    across = np.arange(-reach, reach + 0.5 * p, 0.5 * p)
    heading = np.broadcast_to(np.asarray(heading, float), np.shape(x))[:, None]
    normal = (-np.sin(heading), np.cos(heading))
    px = x[:, None] + across[None, :] * normal[0]
    py = y[:, None] + across[None, :] * normal[1]
    j, i = np.floor(px / p).astype(int), np.floor(py / p).astype(int)
    inside = (i >= 0) & (i < target.shape[0]) & (j >= 0) & (j < target.shape[1])
    i, j = np.clip(i, 0, target.shape[0] - 1), np.clip(j, 0, target.shape[1] - 1)
    offset = ((j + 0.5) * p - x[:, None]) * normal[0] + ((i + 0.5) * p - y[:, None]) * normal[1]
    sag = reach - np.sqrt(np.maximum(reach**2 - offset**2, 0.0))
    within_reach = inside & (np.abs(offset) < reach)
    lacking = within_reach & (np.abs(offset) <= 0.5 * band + 0.5 * p) & (
        floor[i, j] - current.depth_mm[i, j] > settings.tolerance_mm)
    needed = np.where(lacking, floor[i, j] + sag, 0.0).max(axis=1)
    limit = np.where(within_reach, target.depth_mm[i, j] + sag, np.inf).min(axis=1)
    return needed, limit
