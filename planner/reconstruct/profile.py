"""A groove measured across, frame by frame: its depth and its width at the surface.

At each frame the depth is sampled on a line across the groove (the normal to its centre
line). The depth is the profile's peak near the centre line, refined between samples by a
parabola. The width at the surface comes from where the profile falls through half the depth
on each side: the carved section is a circular arc through the bottom (depth ``d``) and the
two surface edges (:func:`targets.carving.groove_profile`), and an arc through the bottom
that is half as deep at a half-width ``u`` meets the surface at a half-width
``sqrt(2 u^2 - d^2 / 2)``. Half depth is read rather than the surface itself because there
the profile is steep and a scan's blur and noise move the crossing least.

A side whose profile rises again before it falls through half depth (another groove beside
this one), or never falls within a gouge's width (a crossing groove, or a floor), is not
measured; the width is then taken from the other side alone, and a frame with neither is
reported as unmeasured.
"""

from dataclasses import dataclass

import numpy as np

from planner.reconstruct.grooves import Groove, depth_along
from targets.heightfield import Heightfield


@dataclass(frozen=True)
class FrameMeasurements:
    """What a groove shows at its frames, arrays of shape (n_frames,).

    Attributes
    ----------
    x_mm, y_mm, heading_deg, s_mm : ndarray
        Where the frames are on the centre line, and the cutting direction there.
    depth_mm, width_mm : ndarray
        Depth below the surface and width at the surface (NaN where unmeasured).
    sides : ndarray of int
        How many sides of the profile gave the width: 2, 1 or 0 (unmeasured).
    """

    x_mm: np.ndarray
    y_mm: np.ndarray
    heading_deg: np.ndarray
    s_mm: np.ndarray
    depth_mm: np.ndarray
    width_mm: np.ndarray
    sides: np.ndarray


def measure_frames(groove: Groove, heightfield: Heightfield, s_mm, reach_mm: float,
                   centre_search_mm: float = 2.0) -> FrameMeasurements:
    """Depth and width of ``groove`` at arc lengths ``s_mm`` (shape (n,)) from its entry.

    Parameters
    ----------
    groove : Groove
    heightfield : Heightfield
        The depths to measure (a lightly smoothed scan, or a target).
    s_mm : array_like, shape (n,)
    reach_mm : float
        How far to each side the profile is followed (the widest half-width looked for).
    centre_search_mm : float
        How far from the centre line the peak may lie.

    Examples
    --------
    >>> import numpy as np
    >>> from robot_model.gouge import DEFAULT_GOUGE
    >>> from targets.board import Board
    >>> from targets.carving import Stroke, carve
    >>> from planner.reconstruct.grooves import detect_grooves
    >>> flat = Heightfield.flat(Board(120, 60), pixel_mm=0.25)
    >>> cut = Stroke.of_gouge(np.array([20.0, 100.0]), np.array([30.0, 30.0]), np.array([2.0, 2.0]), DEFAULT_GOUGE)
    >>> carved = carve(flat, [cut])
    >>> groove = detect_grooves(carved).grooves[0]
    >>> found = measure_frames(groove, carved, [40.0], reach_mm=20.0)
    >>> round(float(found.depth_mm[0]), 2), round(float(found.width_mm[0]), 1)   # the gouge's chord: 12.0 mm
    (2.0, 12.0)
    """
    s = np.asarray(s_mm, float)
    x, y, heading = groove.at(s)
    step = 0.25 * heightfield.pixel_mm
    offsets = np.arange(-np.ceil(reach_mm / step), np.ceil(reach_mm / step) + 1) * step
    normal = np.deg2rad(heading + 90.0)
    px = x[:, None] + offsets[None, :] * np.cos(normal)[:, None]
    py = y[:, None] + offsets[None, :] * np.sin(normal)[:, None]
    profiles = depth_along(heightfield, px.ravel(), py.ravel()).reshape(px.shape)
    depth, width, sides = np.empty(len(s)), np.empty(len(s)), np.empty(len(s), dtype=int)
    for k, profile in enumerate(profiles):
        depth[k], width[k], sides[k] = _across(profile, offsets, step, centre_search_mm)
    return FrameMeasurements(x, y, heading, s, depth, width, sides)


def _across(profile, offsets, step, centre_search_mm):
    """(depth, width, sides) of one profile across the groove."""
    near = np.flatnonzero(np.abs(offsets) <= centre_search_mm)
    k = near[np.argmax(profile[near])]
    depth = profile[k]
    if 0 < k < len(profile) - 1:
        curvature = profile[k - 1] - 2.0 * profile[k] + profile[k + 1]
        if curvature < 0:
            # At the edge of the search the peak may lie beyond it; the parabola is trusted half a step.
            shift = np.clip(0.5 * (profile[k - 1] - profile[k + 1]) / curvature, -0.5, 0.5)
            depth = profile[k] - 0.25 * (profile[k - 1] - profile[k + 1]) * shift
    if depth <= 0.0:
        return 0.0, np.nan, 0
    halves = [h for h in (_half_depth_offset(profile[k:], step, depth),
                          _half_depth_offset(profile[k::-1], step, depth)) if h is not None]
    if not halves:
        return depth, np.nan, 0
    u = float(np.mean(halves))
    surface_half = np.sqrt(max(2.0 * u * u - 0.5 * depth * depth, 0.0))
    return depth, 2.0 * surface_half, len(halves)


def _half_depth_offset(side, step, depth):
    """Distance from the peak at which one side of a profile falls through half ``depth``, or None."""
    level = 0.5 * depth
    below = np.flatnonzero(side <= level)
    if below.size == 0:
        return None
    j = int(below[0])
    # Rising again on the way down means another groove: this side does not show this one's edge.
    if np.any(np.diff(side[: j + 1]) > 0.02 * depth):
        return None
    fraction = (side[j - 1] - level) / max(side[j - 1] - side[j], 1e-12)
    return (j - 1 + fraction) * step
