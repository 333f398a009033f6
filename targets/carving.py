"""The swept-gouge carving geometry: what a set of gouge strokes removes from a heightfield.

A stroke is a polyline of frames, each with the depth of the edge's lowest point and the
width of the groove at the surface. Across the stroke, the groove's cross-section at a frame
is the circular arc through the two surface edges (at ±width/2) and the bottom (at the depth):
for the ideal gouge this is the gouge's own arc (its radius is recovered exactly from a depth
and its chord), and a groove widened by tear-out keeps a round bottom. A groove deeper than a
semicircle of its width (a buried tool) has a semicircular bottom and vertical walls.

Between two frames depth and width vary linearly; the groove ends flat at the first and last
frames (where the tool enters and leaves), and bends are joined round. The removal of many
strokes is their union (the deepest cut at each point), merged with what was already removed.
"""

from dataclasses import dataclass

import numpy as np

from robot_model.gouge import Gouge
from robot_model.values import real_array
from targets.errors import TargetError
from targets.heightfield import Heightfield


@dataclass(frozen=True)
class Stroke:
    """A gouge stroke as a polyline of frames.

    Parameters
    ----------
    x_mm, y_mm : ndarray, shape (n_frames,)
        The frames' positions on the board (the edge's lowest point).
    depth_mm, width_mm : ndarray, shape (n_frames,)
        Groove depth below the surface and width at the surface at each frame.
    name : str

    Examples
    --------
    >>> import numpy as np
    >>> from robot_model.gouge import DEFAULT_GOUGE
    >>> s = Stroke.of_gouge(np.array([10.0, 50.0]), np.array([20.0, 20.0]), np.array([2.0, 2.0]), DEFAULT_GOUGE)
    >>> round(float(s.width_mm[0]), 3), s.length_mm
    (12.0, 40.0)
    """

    x_mm: np.ndarray
    y_mm: np.ndarray
    depth_mm: np.ndarray
    width_mm: np.ndarray
    name: str = "stroke"

    def __post_init__(self):
        arrays = [np.atleast_1d(real_array(getattr(self, k), f"stroke {k}", TargetError, "a number or an array of "
                                           "numbers (mm)")) for k in ("x_mm", "y_mm", "depth_mm", "width_mm")]
        n = arrays[0].shape[0]
        if n < 2 or any(a.shape != (n,) for a in arrays):
            raise TargetError(f"stroke {self.name!r} needs at least 2 frames with x, y, depth and width each of the "
                              f"same length; got shapes {[a.shape for a in arrays]}")
        for key, values in zip(("x_mm", "y_mm", "depth_mm", "width_mm"), arrays):
            bad = ~np.isfinite(values) | ((values < 0) if key in ("depth_mm", "width_mm") else False)
            if np.any(bad):
                k = int(np.flatnonzero(bad)[0])
                raise TargetError(f"{key} of stroke {self.name!r} at frame {k} is {float(values[k])!r}; it must be finite"
                                  + (" and >= 0 mm" if key in ("depth_mm", "width_mm") else ""))
        step = np.hypot(np.diff(arrays[0]), np.diff(arrays[1]))
        if np.any(step <= 1e-9):
            k = int(np.flatnonzero(step <= 1e-9)[0])
            raise TargetError(f"stroke {self.name!r} has frames {k} and {k + 1} at the same place; frames must advance")
        for key, values in zip(("x_mm", "y_mm", "depth_mm", "width_mm"), arrays):
            values.flags.writeable = False
            object.__setattr__(self, key, values)

    @classmethod
    def of_gouge(cls, x_mm, y_mm, depth_mm, gouge: Gouge, name: str = "stroke") -> "Stroke":
        """A stroke of the ideal gouge: each frame's width is the gouge's chord at its depth."""
        depth = np.asarray(depth_mm, dtype=float)
        return cls(x_mm, y_mm, depth, gouge.width_at_depth(depth), name)

    @property
    def length_mm(self) -> float:
        return float(np.hypot(np.diff(self.x_mm), np.diff(self.y_mm)).sum())


def groove_profile(offset_mm, depth_mm, width_mm):
    """Removal depth at a lateral ``offset_mm`` from a groove's centre line (broadcasting).

    The arc through (±width/2, 0) and (0, depth): radius (width²/4 + depth²) / (2 depth), or
    width/2 with vertical walls where the groove is deeper than that semicircle.
    """
    d = np.asarray(depth_mm, dtype=float)
    half = 0.5 * np.asarray(width_mm, dtype=float)
    safe_d = np.where(d > 0, d, 1.0)
    radius = np.where(d <= half, (half * half + d * d) / (2.0 * safe_d), half)
    u = np.abs(offset_mm)
    inside = (u <= half) & (d > 0)
    bottom = d - radius + np.sqrt(np.maximum(radius * radius - u * u, 0.0))
    return np.where(inside, np.clip(bottom, 0.0, None), 0.0)


def carve(heightfield: Heightfield, strokes) -> Heightfield:
    """The heightfield after cutting every stroke: at each pixel the deepest of what was
    removed before and what any stroke removes there.

    Each segment and each bend is evaluated only on the pixels its groove can reach (a box
    around it), so the cost grows with the carved area, not with the board times the strokes.
    """
    depth = np.array(heightfield.depth_mm)
    p = heightfield.pixel_mm
    for stroke in strokes:
        x, y, d, w = stroke.x_mm, stroke.y_mm, stroke.depth_mm, stroke.width_mm
        for k in range(len(x) - 1):
            _cut_segment(depth, p, x[k], y[k], x[k + 1], y[k + 1], d[k], d[k + 1], w[k], w[k + 1])
        for k in _bends(x, y):
            _cut_disc(depth, p, x[k], y[k], d[k], w[k])
    return heightfield.with_depth(depth)


def _cut_segment(depth, p, x0, y0, x1, y1, d0, d1, w0, w1):
    reach = 0.5 * max(w0, w1)
    box = _box(depth.shape, p, min(x0, x1) - reach, max(x0, x1) + reach, min(y0, y1) - reach, max(y0, y1) + reach)
    if box is None:
        return
    rows, cols, px, py = box
    dx, dy = x1 - x0, y1 - y0
    length2 = dx * dx + dy * dy
    t = ((px - x0) * dx + (py - y0) * dy) / length2
    offset = ((px - x0) * dy - (py - y0) * dx) / np.sqrt(length2)
    within = (t >= 0.0) & (t <= 1.0)   # flat ends: the groove stops at the end frames
    removal = groove_profile(offset, d0 + t * (d1 - d0), w0 + t * (w1 - w0))
    region = depth[rows, cols]
    np.maximum(region, np.where(within, removal, 0.0), out=region)
    depth[rows, cols] = region


def _cut_disc(depth, p, x0, y0, d0, w0):
    reach = 0.5 * w0
    box = _box(depth.shape, p, x0 - reach, x0 + reach, y0 - reach, y0 + reach)
    if box is None:
        return
    rows, cols, px, py = box
    region = depth[rows, cols]
    np.maximum(region, groove_profile(np.hypot(px - x0, py - y0), d0, w0), out=region)
    depth[rows, cols] = region


def _box(shape, p, x_low, x_high, y_low, y_high):
    """Pixel slices and centre coordinates of the pixels whose centres may lie in a box."""
    j0, j1 = max(int(np.floor(x_low / p - 0.5)), 0), min(int(np.ceil(x_high / p + 0.5)), shape[1])
    i0, i1 = max(int(np.floor(y_low / p - 0.5)), 0), min(int(np.ceil(y_high / p + 0.5)), shape[0])
    if j0 >= j1 or i0 >= i1:
        return None
    px = ((np.arange(j0, j1) + 0.5) * p)[None, :]
    py = ((np.arange(i0, i1) + 0.5) * p)[:, None]
    return slice(i0, i1), slice(j0, j1), px, py


def _bends(x, y):
    """Interior frames where the polyline turns: there the groove is joined round."""
    dx, dy = np.diff(x), np.diff(y)
    cross = dx[:-1] * dy[1:] - dy[:-1] * dx[1:]
    dot = dx[:-1] * dx[1:] + dy[:-1] * dy[1:]
    turns = (np.abs(cross) > 1e-9 * np.hypot(dx[:-1], dy[:-1]) * np.hypot(dx[1:], dy[1:])) | (dot < 0)
    return np.flatnonzero(turns) + 1


def stroke_below_surface(x_mm, y_mm, surface_mm, depth_mm, width_mm, gouge: Gouge, name: str = "stroke") -> Stroke:
    """A groove cut ``depth_mm`` below a surface ``surface_mm`` deep, ``width_mm`` wide there.

    Returned as a :class:`Stroke` measured from the board's top, which :func:`carve` sweeps:
    the gouge's arc with its lowest point at ``surface + depth``; a groove that came out wider
    (or narrower) than the gouge's chord at its depth keeps that ratio of width to chord.
    """
    depth = np.maximum(np.asarray(depth_mm, float), 0.0)
    absolute = np.asarray(surface_mm, float) + depth
    chord = gouge.width_at_depth(depth)
    ratio = np.clip(np.divide(np.asarray(width_mm, float), chord, out=np.ones_like(chord), where=chord > 1e-9), 0.5, 2.0)
    width = np.where(depth > 0, gouge.width_at_depth(absolute) * ratio, 0.0)
    return Stroke(x_mm, y_mm, np.where(depth > 0, absolute, 0.0), width, name)
