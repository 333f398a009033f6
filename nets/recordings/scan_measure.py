"""A recorded cut's groove measured on a scan's removal field: depth and width per frame, carved length.

The definitions follow the virtual workshop's (nets/workshop/physics.py), so that a scanned
row and a simulated one mean the same:

- **depth**: the groove's deepest removal in the cross-section across the cut's heading at
  the frame (the depth of the edge's lowest point). The deepest sample within
  ``search_mm`` of the path finds the groove; a parabola fitted to the bottom around it
  (within ``bottom_mm``, least squares, on cross-sections averaged over ``along_mm`` either
  side along the heading) gives its depth, which averages out the scan's noise that the
  deepest sample alone would add.
- **width**: the groove's width at the surface. The edges are found where the
  cross-section falls below ``edge_fraction`` of the depth (never below the threshold
  ``threshold_mm``, the 0.2 mm a photogrammetric scan resolves,
  ``TOLERANCES.removal_depth_mm``), between samples: there the scan's noise is small
  against the slope, and the pixel that straddles the groove's sharp rim is left out. The
  circular arc through those two points and the bottom (the gouge's section, and the
  groove of targets' carving geometry) is then followed up to the surface: width = its
  chord at z = 0. For an exact gouge section this is exact.
- A frame whose depth does not pass the threshold, or whose groove is narrower than
  ``min_width_mm`` at it, carved nothing the scan can see: its depth and width read 0 (as
  the workshop's photogrammetry reads them).
- **length**: the carved length along the path, from where the depth first passes the
  threshold to where it last does (each end interpolated between samples taken every
  ``step_mm``), the same as the workshop's. The path is extended straight by
  ``run_out_mm`` beyond its first and last frames, since a groove runs on past the last
  frame as the chip breaks off; the extension counts only as far as the groove goes on
  unbroken from the path.

A frame where the scan saw too little of the cross-section (a hole, the edge of the scan)
gets NaN for what it could not measure. Grooves that overlap are measured as one.
"""

from dataclasses import dataclass

import numpy as np

from nets.errors import ScanError
from nets.recordings.removal_field import RemovalField
from robot_model.tolerances import TOLERANCES


@dataclass(frozen=True)
class GrooveGauge:
    """How a groove is measured across and along a cut (see the module's notes).

    Attributes
    ----------
    threshold_mm : float
        Removal that counts as carved (mm).
    search_mm : float
        How far either side of the path the groove's bottom is looked for (mm): the
        motion-capture path and the scan's registration each miss by a little.
    across_mm : float
        Half the length of the cross-section searched for the groove's edges (mm).
    along_mm : float
        Half the length along the heading over which a frame's cross-sections are averaged
        (mm); the carved length is found on single cross-sections.
    bottom_mm : float
        Half-width of the bottom the parabola is fitted to (mm).
    edge_fraction : float
        The edges are found at this fraction of the depth (never below ``threshold_mm``).
    min_width_mm : float
        Narrowest groove at the threshold that counts as carved (mm): a bump narrower than
        this is the scan's noise (it spans about a vertex), not a gouge's cut.
    step_mm : float, optional
        Spacing of the samples across and along (mm); default half the field's pixel.
    run_out_mm : float
        Extension of the path beyond its end frames for the carved length (mm).
    """

    threshold_mm: float = TOLERANCES.removal_depth_mm
    search_mm: float = 3.0
    across_mm: float = 15.0
    along_mm: float = 0.5
    bottom_mm: float = 1.5
    edge_fraction: float = 0.25
    min_width_mm: float = 1.0
    step_mm: float | None = None
    run_out_mm: float = 15.0


@dataclass(frozen=True, eq=False)
class CutMeasurement:
    """One cut's groove as the scan shows it.

    Attributes
    ----------
    depth_mm, width_mm : ndarray, shape (n_frames,)
        Depth below the surface and width at the surface at each frame (mm; 0 where
        nothing was carved, NaN where the scan saw too little).
    length_mm : float
        Carved length along the path (mm).
    offset_mm : ndarray, shape (n_frames,)
        Where the groove's bottom lies across the path (mm, left of the heading positive;
        NaN where nothing was carved): the miss of the recorded path and the registration.
    """

    depth_mm: np.ndarray
    width_mm: np.ndarray
    length_mm: float
    offset_mm: np.ndarray


def measure_cut(removal: RemovalField, x_mm, y_mm, heading_deg, *, gauge: GrooveGauge = GrooveGauge(),
                cut: str = "the cut") -> CutMeasurement:
    """Measure a recorded cut's groove on a removal field at each of its frames.

    Parameters
    ----------
    removal : RemovalField
        The scanned board's removal, in the board frame.
    x_mm, y_mm, heading_deg : array_like, shape (n_frames,)
        The cut's frames on the board (mm) and its direction there (degrees from x).
    gauge : GrooveGauge
        The measuring settings.
    cut : str
        What to call the cut in messages.

    Returns
    -------
    CutMeasurement

    Raises
    ------
    ScanError
        For frames that are not finite, of unequal lengths, or off the board.

    Examples
    --------
    A groove of a 10 mm radius gouge, 2 mm deep, along y = 10 mm from x = 5 to 35 mm:

    >>> import numpy as np
    >>> field = RemovalField(np.zeros((40, 80)), 0.5)
    >>> y = field.y_mm[:, None] - 10.0
    >>> x = field.x_mm[None, :]
    >>> groove = np.maximum(2.0 - 10.0 + np.sqrt(np.maximum(100.0 - y**2, 0.0)), 0.0)
    >>> field = RemovalField(np.where((x >= 5) & (x <= 35), groove, 0.0), 0.5)
    >>> cut = measure_cut(field, [10.0, 20.0, 30.0], [10.0, 10.0, 10.0], [0.0, 0.0, 0.0])
    >>> np.round(cut.depth_mm, 2), np.round(cut.width_mm, 2), round(cut.length_mm)
    (array([2., 2., 2.]), array([12., 12., 12.]), 30)
    """
    x, y, heading = _frames(removal, x_mm, y_mm, heading_deg, cut)
    step = gauge.step_mm or 0.5 * removal.pixel_mm
    depth, width, offset = _cross_sections(removal, x, y, heading, gauge, step, gauge.along_mm)
    return CutMeasurement(depth, width, _carved_length(removal, x, y, heading, gauge, step), offset)


def _frames(removal, x_mm, y_mm, heading_deg, cut):
    arrays = [np.atleast_1d(np.asarray(v, dtype=float)) for v in (x_mm, y_mm, heading_deg)]
    n = arrays[0].shape
    if len(n) != 1 or n[0] == 0 or any(a.shape != n for a in arrays):
        raise ScanError(f"{cut}: x_mm, y_mm and heading_deg must be 1-D and of one length >= 1; got shapes "
                        f"{[a.shape for a in arrays]}")
    for name, values in zip(("x_mm", "y_mm", "heading_deg"), arrays):
        if not np.isfinite(values).all():
            k = int(np.flatnonzero(~np.isfinite(values))[0])
            raise ScanError(f"{cut}: {name} at frame {k} is {values[k]}; it must be finite")
    x, y, heading = arrays
    off = (x < 0) | (x > removal.length_mm) | (y < 0) | (y > removal.width_mm)
    if off.any():
        k = int(np.flatnonzero(off)[0])
        raise ScanError(f"{cut}: frame {k} at x {x[k]:g} mm, y {y[k]:g} mm is off the scanned board (x 0 to "
                        f"{removal.length_mm:g} mm, y 0 to {removal.width_mm:g} mm)")
    return x, y, heading


def _cross_sections(removal, x, y, heading_deg, gauge, step, along_mm):
    """Depth, width and offset (each shape (m,)) of the groove across each point's heading.

    The cross-sections are averaged over ``along_mm`` either side along the heading.
    """
    offsets = np.arange(-np.floor(gauge.across_mm / step), np.floor(gauge.across_mm / step) + 1) * step
    along = np.arange(-np.floor(along_mm / step), np.floor(along_mm / step) + 1) * step
    heading = np.deg2rad(heading_deg)
    ux, uy = np.cos(heading)[:, None, None], np.sin(heading)[:, None, None]
    u, v = offsets[None, :, None], along[None, None, :]
    samples = removal.sample(x[:, None, None] + v * ux - u * uy, y[:, None, None] + v * uy + u * ux)
    # Averaging a few cross-sections along the groove thins the scan's noise; its depth
    # changes little over a millimetre.
    seen_count = np.isfinite(samples).sum(axis=2)
    profile = np.where(seen_count > 0, np.where(np.isfinite(samples), samples, 0.0).sum(axis=2)
                       / np.maximum(seen_count, 1), np.nan)
    rows = np.arange(len(x))
    threshold = gauge.threshold_mm

    searched = np.where((np.abs(offsets) <= gauge.search_mm) & np.isfinite(profile), profile, -np.inf)
    centre = np.argmax(searched, axis=1)
    seen = np.isfinite(searched[rows, centre])
    # The groove's extent at the threshold bounds the bottom's fit; its edges are then taken
    # at the edge level, clear of the pixel that straddles the groove's sharp rim.
    left, right, low_mm, high_mm, extent_seen = _edges(profile, offsets, centre, np.full(len(x), threshold), step)
    depth, bottom_mm = _fitted_bottom(profile, offsets, centre, left, right, gauge.bottom_mm)
    level = np.maximum(threshold, gauge.edge_fraction * depth)
    _, _, left_mm, right_mm, edges_seen = _edges(profile, offsets, centre, level, step)
    # A bump narrower than min_width_mm at the threshold is the scan's noise, not a gouge's cut.
    wide = ~extent_seen | (high_mm - low_mm >= gauge.min_width_mm)
    carved = seen & (profile[rows, centre] > threshold) & (depth > threshold) & wide
    width = np.where(edges_seen, _surface_chord(0.5 * (right_mm - left_mm), depth, level), np.nan)
    depth = np.where(seen, np.where(carved, depth, 0.0), np.nan)
    width = np.where(seen, np.where(carved, width, 0.0), np.nan)
    offset = np.where(carved, bottom_mm, np.nan)
    return depth, width, offset


def _edges(profile, offsets, centre, level_mm, step):
    """Where each cross-section falls below ``level_mm`` either side of its bottom sample.

    Returns the indices of the first samples below the level (or unseen) on the left and
    right, shape (m,) each (-1 and len(offsets) where none), the crossings between samples
    (mm across), and whether both crossings were seen.
    """
    columns = np.arange(len(offsets))
    rows = np.arange(len(profile))
    stop = ~(profile >= level_mm[:, None])
    left = np.where(stop & (columns < centre[:, None]), columns, -1).max(axis=1)
    right = np.where(stop & (columns > centre[:, None]), columns, len(offsets)).min(axis=1)
    left_c, right_c = np.clip(left, 0, len(offsets) - 2), np.clip(right, 1, len(offsets) - 1)
    low_l, high_l = profile[rows, left_c], profile[rows, left_c + 1]
    high_r, low_r = profile[rows, right_c - 1], profile[rows, right_c]
    seen = (left >= 0) & (right < len(offsets)) & np.isfinite(low_l) & np.isfinite(low_r)
    left_mm = offsets[left_c] + step * (level_mm - low_l) / np.where(high_l > low_l, high_l - low_l, 1.0)
    right_mm = offsets[right_c - 1] + step * (high_r - level_mm) / np.where(high_r > low_r, high_r - low_r, 1.0)
    return left, right, left_mm, right_mm, seen


def _fitted_bottom(profile, offsets, centre, left, right, half_width_mm):
    """Depth and offset of a parabola least-squares fitted to each groove's bottom, shape (m,) each.

    It takes the samples within ``half_width_mm`` of the deepest one and inside the groove's
    edges; where fewer than three, or the fit is not a valley with its lowest point among
    them, the deepest sample stands.
    """
    rows, columns = np.arange(len(profile)), np.arange(len(offsets))
    centre_mm = offsets[centre]
    v = offsets[None, :] - centre_mm[:, None]
    use = ((np.abs(v) <= half_width_mm) & (columns > left[:, None]) & (columns < right[:, None])
           & np.isfinite(profile))
    weight = use.astype(float)
    r = np.where(use, profile, 0.0)
    moments = np.stack([np.sum(weight * v**p, axis=1) for p in range(5)], axis=1)
    targets = np.stack([np.sum(r * v**p, axis=1) for p in range(3)], axis=1)
    normal = np.stack([moments[:, 0:3], moments[:, 1:4], moments[:, 2:5]], axis=1)
    fittable = use.sum(axis=1) >= 3
    normal[~fittable] = np.eye(3)
    safe = np.abs(np.linalg.det(normal)) > 1e-12
    normal[~safe] = np.eye(3)
    a, b, c = np.linalg.solve(normal, targets[..., None])[..., 0].T
    vertex = -b / np.where(c < 0, 2.0 * c, -1.0)
    fitted = fittable & safe & (c < 0) & (np.abs(vertex) <= half_width_mm)
    deepest = profile[rows, centre]
    depth = np.where(fitted, a + b * vertex + c * vertex**2, deepest)
    return depth, np.where(fitted, centre_mm + vertex, centre_mm)


def _surface_chord(half_mm, depth_mm, level_mm):
    """Chord at the surface of the arc through (±half, at ``level`` removal) and the bottom at ``depth``.

    Above the arc's centre (a groove deeper than its semicircle) its walls stand vertical,
    as targets' carving geometry has them.
    """
    rise = np.maximum(depth_mm - level_mm, 1e-12)
    radius = (half_mm**2 + rise**2) / (2.0 * rise)
    half_surface = np.where(depth_mm <= radius, np.sqrt(np.maximum(2.0 * radius * depth_mm - depth_mm**2, 0.0)),
                            radius)
    return 2.0 * half_surface


def _carved_length(removal, x, y, heading_deg, gauge, step):
    """Carved length (mm) along the path and its straight run-outs (see the module's notes)."""
    s_frames = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    total = s_frames[-1]
    s = np.arange(-gauge.run_out_mm, total + gauge.run_out_mm + 0.5 * step, step)
    heading = np.rad2deg(np.unwrap(np.deg2rad(heading_deg)))
    along = np.interp(s, s_frames, heading) if len(x) > 1 else np.full(len(s), heading[0])
    # On the path, positions follow the polyline; beyond it, straight on along the end headings.
    px, py = np.interp(s, s_frames, x), np.interp(s, s_frames, y)
    before, after = s < 0, s > total
    px = np.where(before, x[0] + s * np.cos(np.deg2rad(heading[0])), px)
    py = np.where(before, y[0] + s * np.sin(np.deg2rad(heading[0])), py)
    px = np.where(after, x[-1] + (s - total) * np.cos(np.deg2rad(heading[-1])), px)
    py = np.where(after, y[-1] + (s - total) * np.sin(np.deg2rad(heading[-1])), py)
    # Unaveraged, so that an abrupt end of the groove stays where it is.
    depth, _, _ = _cross_sections(removal, px, py, along, gauge, step, 0.0)
    carved = depth > gauge.threshold_mm
    on_path = carved & ~before & ~after
    if not on_path.any():
        return 0.0
    first, last = np.flatnonzero(on_path)[[0, -1]]
    # The groove goes on into the run-outs only unbroken from the path.
    breaks = np.flatnonzero(~carved)
    first = (breaks[breaks < first].max() + 1) if (breaks < first).any() else 0
    last = (breaks[breaks > last].min() - 1) if (breaks > last).any() else len(s) - 1
    threshold = gauge.threshold_mm
    start = s[first] - step * _crossing_fraction(depth, first, first - 1, threshold)
    end = s[last] + step * _crossing_fraction(depth, last, last + 1, threshold)
    return float(end - start)


def _crossing_fraction(depth, inside, outside, threshold) -> float:
    """How far (0 to 1 of a step) from the carved sample ``inside`` toward ``outside`` the depth crosses the threshold."""
    if not 0 <= outside < len(depth) or not np.isfinite(depth[outside]):
        return 0.0
    drop = depth[inside] - depth[outside]
    return float(np.clip((depth[inside] - threshold) / drop, 0.0, 1.0)) if drop > 0 else 0.0
