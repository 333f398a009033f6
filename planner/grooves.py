"""The groove a cut leaves, from its frames' depth and width: one rule for what the planner
expects a cut to carve, for the plan's belief, and for what the workshop really carved.

A cut's frames sit mid-way in segments of equal length, so its groove runs from half a segment
before the first frame to half a segment after the last, along those frames' headings; the end
segments keep the first and last frames' surface, depth and width (the groove ends flat, as
``targets.carving`` sweeps it).
"""

import numpy as np

from robot_model.gouge import Gouge
from targets.carving import Stroke, stroke_below_surface


def half_segment_mm(s_mm) -> float:
    """How far a cut's groove runs past its first and last frames: half their spacing (mm).

    A lone frame sits mid-way in a segment that starts at the cut's start, ``s_mm[0]`` before it.

    Examples
    --------
    >>> half_segment_mm([2.5, 7.5, 12.5]), half_segment_mm([2.5])
    (2.5, 2.5)
    """
    s = np.asarray(s_mm, dtype=float)
    return float(0.5 * (s[1] - s[0]) if s.size > 1 else s[0])


def cut_groove(x_mm, y_mm, heading_deg, half_segment: float, surface_mm, depth_mm, width_mm, gouge: Gouge,
               name: str = "stroke") -> Stroke:
    """The groove of a cut from segment end to end, as a :class:`targets.carving.Stroke`.

    Parameters
    ----------
    x_mm, y_mm, surface_mm, depth_mm, width_mm : array_like, shape (n_frames,)
        The frames' positions, the depth of the surface each meets below the board's top, and the
        groove's depth below that surface and its width there.
    heading_deg : float or array_like, shape (n_frames,)
        The direction of travel from the board's x axis, for the whole cut or at each frame: the
        groove starts back along the first frame's heading and ends on along the last frame's.
    half_segment : float
        How far the groove runs before the first frame and after the last (mm), as
        :func:`half_segment_mm` gives it.
    gouge : Gouge
    name : str

    Returns
    -------
    Stroke
        Of n_frames + 2 points, measured from the board's top, ready for ``targets.carving.carve``.

    Examples
    --------
    >>> from robot_model.gouge import DEFAULT_GOUGE
    >>> groove = cut_groove([10.0, 20.0], [5.0, 5.0], 0.0, 5.0, [0.0, 0.0], [2.0, 2.0], [12.0, 12.0], DEFAULT_GOUGE)
    >>> groove.x_mm.tolist(), groove.length_mm
    ([5.0, 10.0, 20.0, 25.0], 20.0)
    >>> turning = cut_groove([10.0, 20.0], [5.0, 5.0], [0.0, 90.0], 5.0, [0.0, 0.0], [2.0, 2.0], [12.0, 12.0],
    ...                      DEFAULT_GOUGE)
    >>> turning.x_mm.round(9).tolist(), turning.y_mm.round(9).tolist()
    ([5.0, 10.0, 20.0, 20.0], [5.0, 5.0, 5.0, 10.0])
    """
    x, y = np.asarray(x_mm, dtype=float), np.asarray(y_mm, dtype=float)
    heading = np.deg2rad(np.broadcast_to(np.asarray(heading_deg, dtype=float), x.shape))
    c, s = np.cos(heading[[0, -1]]), np.sin(heading[[0, -1]])
    xs = np.r_[x[0] - half_segment * c[0], x, x[-1] + half_segment * c[1]]
    ys = np.r_[y[0] - half_segment * s[0], y, y[-1] + half_segment * s[1]]
    ends = lambda v: np.r_[v[0], v, v[-1]]
    surface, depth, width = (ends(np.asarray(v, dtype=float)) for v in (surface_mm, depth_mm, width_mm))
    return stroke_below_surface(xs, ys, surface, depth, width, gouge, name)
