"""A form's valley lines, and lines along them: the geometry under :mod:`targets.form_strokes`.

The centre lines of a region's deepest band, thinned to a skeleton and traced (or, where that band breaks
into short pieces, the lines along its valleys' bottoms), smoothed, moved across onto the middle (or the
bottom) of the floor and carried on past their ends; lines offset from them; chord frames along a line.
"""

import numpy as np
from scipy import ndimage

_BAND_FRACTION = 0.25
"""The deepest band: pixels whose floor is within this share of the deepest floor nearby."""
_SAMPLES_PER_PIXEL = 4
"""Points per pixel along a traced line (its dense form, which frames are placed on)."""
_SMOOTHING_PIXELS = 1.5
"""Standard deviation of the Gaussian that smooths a traced line, in pixels along it."""
_RECENTRE_STEPS = 3
"""Times a traced line is moved onto the middle of the floor and smoothed again."""
_BOTTOM_BEND = 0.25
"""A valley's bottom line is traced where the floor bends across it at least this share of the
gouge section's curvature (1 / radius)."""
_BOTTOM_ELONGATION = 2.0
"""... and, where it also bends down along it, at least this many times more tightly across (a line,
not a bowl's centre)."""
_EXTENSION_TURN_DEG = 30.0
"""The most a valley line turns where it is carried on past its ends (deg)."""
_STEADY_TURN_DEG = 2.0
"""A line's heading near its end that strays further than this from a steady turn: it wiggles."""


def valley_lines(floor, region, rows, cols, p, radius_mm, bottoms=False):
    """The centre lines of the deepest band of the region's ``floor`` (mm, 0 outside the region), or
    with ``bottoms`` the lines along its valleys' bottoms (`_valley_bottoms`):
    ``(points (m, 2) mm, closed, length_mm)`` per line, the length before the line is carried on
    past its ends.

    Every traced line is kept but spurs and specks: a line shorter than ``radius_mm`` goes where a
    longer one runs in the same part of the band, and one that smooths to under two pixels
    always. An open line is carried on past its ends, as it curves there, as far as the floor
    goes (the band stops short of where the floor does, and a skeleton forks where it ends).
    """
    half = int(np.ceil(radius_mm / p))
    # All of it on the region's box, a gouge's reach wider: a region is often a small part of the board.
    r0, c0 = max(int(rows.min()) - half - 1, 0), max(int(cols.min()) - half - 1, 0)
    box = np.s_[r0:int(rows.max()) + half + 2, c0:int(cols.max()) + half + 2]
    region, floor = region[box], floor[box]
    origin = np.array([c0, r0]) * p
    if bottoms:
        band = region & ndimage.binary_dilation(_valley_bottoms(floor, p, radius_mm), np.ones((3, 3)))
        # The bottoms of one valley, a pixel or two apart, enclose specks whose skeleton is a loop; a
        # hole as wide as the gouge is the inside of a ring, and stays.
        holes, n_holes = ndimage.label(ndimage.binary_fill_holes(band) & ~band)
        small = np.flatnonzero(np.bincount(holes.ravel(), minlength=n_holes + 1)[1:] < (radius_mm / p) ** 2) + 1
        band |= np.isin(holes, small)
    else:
        nearby = ndimage.maximum_filter(np.where(region, floor, 0.0), size=2 * half + 1)
        band = region & (floor >= (1.0 - _BAND_FRACTION) * nearby)
    labels, _ = ndimage.label(band, structure=np.ones((3, 3)))
    lines = []
    for chain, closed in _trace(_thin(band)):
        points = (chain[:, ::-1] + 0.5) * p
        length = float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0
        lines.append((points, closed, length, labels[chain[0, 0], chain[0, 1]]))
    longest = {}
    for _, _, length, label in lines:
        longest[label] = max(longest.get(label, 0.0), length)
    out = []
    for points, closed, length, label in lines:
        if len(points) >= 2 and (length >= radius_mm or length == longest[label]):
            points = _smooth(points, closed, p)
            # The floor beside a bottom line may run on into the next valley (overlapping rows), whose
            # weight would pull a centroid off this one; the bottom itself is found between pixels.
            points = _to_bottom(points, closed, floor, p) if bottoms else _recentre(points, closed, floor, p, radius_mm)
            length = float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) >= 2 else 0.0
            if length >= 2 * p:
                points = points if closed else _extend(points, floor, p, radius_mm)
                out.append((points + origin, closed, length))
    return out


def _valley_bottoms(floor, p, radius_mm):
    """Pixels on the bottom line of a valley: deepest across the floor's strongest bend, where that bend
    is at least ``_BOTTOM_BEND`` as tight as the gouge's section and much tighter than the bend along it.

    The deepest band alone breaks a valley whose floor rises and falls along it (a row of scoops
    that overlap, each shallower where the next begins) into pieces each shorter than a cut; its
    bottom line runs on through the shallow parts. The bend is the Hessian of the floor smoothed
    over a pixel (a ridge detector in the sense of Eberly et al., "Ridges for image analysis", 1994).
    """
    smooth = ndimage.gaussian_filter(floor, 1.0)
    gy, gx = np.gradient(smooth, p)
    gyy, gyx = np.gradient(gy, p)
    gxy, gxx = np.gradient(gx, p)
    twist = 0.5 * (gxy + gyx)
    mean, spread = 0.5 * (gxx + gyy), np.hypot(0.5 * (gxx - gyy), twist)
    across, along = mean - spread, mean + spread          # the bends across and along the valley (1/mm)
    angle = 0.5 * np.arctan2(2.0 * twist, gxx - gyy) + 0.5 * np.pi   # the direction of the bend across
    rows, cols = np.indices(floor.shape)
    step = [np.sin(angle), np.cos(angle)]
    ahead = ndimage.map_coordinates(smooth, [rows + step[0], cols + step[1]], order=1, mode="nearest")
    behind = ndimage.map_coordinates(smooth, [rows - step[0], cols - step[1]], order=1, mode="nearest")
    # Along the valley the floor may bend either way: up into a dip between two scoops, which the
    # bottom line runs through, or down less tightly than across (a bowl bends alike both ways).
    bent = (across < -_BOTTOM_BEND / radius_mm) & (along > across / _BOTTOM_ELONGATION)
    return bent & (smooth >= ahead) & (smooth >= behind)


def _thin(mask):
    """The one-pixel skeleton of a mask (Zhang and Suen's thinning, 1984), shape of the mask."""
    if not mask.any():
        return mask.copy()
    (r0, r1), (c0, c1) = [(int(a.min()), int(a.max()) + 1) for a in np.nonzero(mask)]
    image = np.pad(mask[r0:r1, c0:c1], 1).astype(np.uint8)
    centre = image[1:-1, 1:-1]
    while True:
        changed = False
        for step in (0, 1):
            ring = [image[:-2, 1:-1], image[:-2, 2:], image[1:-1, 2:], image[2:, 2:],
                    image[2:, 1:-1], image[2:, :-2], image[1:-1, :-2], image[:-2, :-2]]   # P2 ... P9
            p2, _, p4, _, p6, _, p8, _ = ring
            count = sum(r.astype(int) for r in ring)
            crossings = sum(((a == 0) & (b == 1)).astype(int) for a, b in zip(ring, ring[1:] + ring[:1]))
            if step == 0:
                spare = (p2 * p4 * p6 == 0) & (p4 * p6 * p8 == 0)
            else:
                spare = (p2 * p4 * p8 == 0) & (p2 * p6 * p8 == 0)
            delete = (centre == 1) & (count >= 2) & (count <= 6) & (crossings == 1) & spare
            if delete.any():
                centre[delete] = 0
                changed = True
        if not changed:
            break
    out = np.zeros_like(mask)
    out[r0:r1, c0:c1] = centre.astype(bool)
    return out


_RING = ((-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1))


def _trace(skeleton):
    """The skeleton as chains of pixels, ``(pixels (m, 2) as (row, col), closed)`` each.

    Junctions (pixels with three or more branches leaving them) are taken out first, so that
    what remains falls into simple chains and loops.
    """
    padded = np.pad(skeleton, 1)
    ring = [padded[1 + dr:padded.shape[0] - 1 + dr, 1 + dc:padded.shape[1] - 1 + dc] for dr, dc in _RING]
    crossings = sum((~a & b).astype(int) for a, b in zip(ring, ring[1:] + ring[:1]))
    free = skeleton & (crossings < 3)
    neighbours = ndimage.convolve(free.astype(int), np.ones((3, 3), int), mode="constant") - 1
    pixels = np.argwhere(free)
    starts = [tuple(ij) for ij in pixels[np.argsort(neighbours[free], kind="stable")]]   # chain ends first
    remaining = set(starts)
    chains = []
    for start in starts:
        if start not in remaining:
            continue
        chain = [start]
        remaining.discard(start)
        while True:
            step = _next(chain[-1], remaining)
            if step is None:
                break
            chain.append(step)
            remaining.discard(step)
        closed = len(chain) > 3 and max(abs(chain[0][0] - chain[-1][0]), abs(chain[0][1] - chain[-1][1])) <= 1
        chains.append((np.array(chain), closed))
    return chains


def _next(ij, pixels):
    """The next pixel of a chain: a side neighbour before a corner one, so that no pixel of a
    staircase is stepped over."""
    for dr, dc in _RING[::2] + _RING[1::2]:
        if (ij[0] + dr, ij[1] + dc) in pixels:
            return ij[0] + dr, ij[1] + dc
    return None


def _dense(points, closed, step):
    """The polyline resampled every ``step`` along its length (closed: back to its start)."""
    if closed:
        points = np.vstack([points, points[:1]])
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(points, axis=0).T))]
    n = max(int(np.ceil(s[-1] / step)), 1)
    at = np.linspace(0.0, s[-1], n + 1)
    out = np.column_stack([np.interp(at, s, points[:, 0]), np.interp(at, s, points[:, 1])])
    return out[:-1] if closed else out


def _smooth(points, closed, p):
    """The polyline smoothed along its length, resampled every ``p / _SAMPLES_PER_PIXEL``."""
    step = p / _SAMPLES_PER_PIXEL
    dense = _dense(points, closed, step)
    smooth = ndimage.gaussian_filter1d(dense, _SMOOTHING_PIXELS * _SAMPLES_PER_PIXEL, axis=0,
                                       mode="wrap" if closed else "nearest")
    return _dense(smooth, closed, step) if len(smooth) > 1 else smooth


def _tangents(points, closed):
    """Unit tangents of a dense polyline, shape (m, 2)."""
    if closed:
        d = np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0)
    else:
        d = np.gradient(points, axis=0)
    return d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]


def _recentre(points, closed, floor, p, reach_mm):
    """The line moved across onto the middle of the floor: each point to the centroid, along its
    normal, of the floor that runs on unbroken from it within ``reach_mm`` (a gouge's reach)."""
    across = np.arange(-reach_mm, reach_mm + 0.5 * p, 0.5 * p)
    middle = int(np.argmin(np.abs(across)))
    for _ in range(_RECENTRE_STEPS):
        t = _tangents(points, closed)
        normal = np.column_stack([-t[:, 1], t[:, 0]])
        # Measured at one point a pixel, and shifted in between as the smoothing would anyway.
        measured = np.r_[np.arange(0, len(points), _SAMPLES_PER_PIXEL), len(points) - 1]
        at = points[measured, None, :] + across[None, :, None] * normal[measured, None, :]
        value = ndimage.map_coordinates(floor, [at[..., 1] / p - 0.5, at[..., 0] / p - 0.5], order=1, cval=0.0)
        # The unbroken run through the point: the samples between the nearest gaps either side.
        gap = value <= 0.0
        left = np.where(gap[:, :middle + 1], np.arange(middle + 1), -1).max(axis=1)
        right = np.where(gap[:, middle:], np.arange(middle, across.size), across.size).min(axis=1)
        k = np.arange(across.size)
        weight = np.where((k > left[:, None]) & (k < right[:, None]), value, 0.0)
        total = weight.sum(axis=1)
        shift = np.divide((weight * across).sum(axis=1), total, out=np.zeros(len(measured)), where=total > 0)
        shift = np.interp(np.arange(len(points)), measured, np.clip(shift, -p, p))
        points = _smooth(points + shift[:, None] * normal, closed, p)
    return points


def _to_bottom(points, closed, floor, p):
    """The line moved across onto the deepest point of the floor, between pixels: each point by the
    vertex of the parabola through the floor a pixel either side of it along its normal (a traced
    pixel centre is up to half a pixel off the bottom, and a gouge cut that far off a valley of its
    own section leaves one side short or overcuts the other)."""
    for _ in range(_RECENTRE_STEPS):
        t = _tangents(points, closed)
        normal = np.column_stack([-t[:, 1], t[:, 0]])
        at = points[:, None, :] + np.array([-p, 0.0, p])[None, :, None] * normal[:, None, :]
        before, here, after = ndimage.map_coordinates(floor, [at[..., 1] / p - 0.5, at[..., 0] / p - 0.5],
                                                      order=1, mode="nearest").T
        bend = before - 2.0 * here + after   # < 0 at a bottom (the floor is the depth, deepest there)
        shift = np.divide(0.5 * p * (before - after), bend, out=np.zeros(len(points)), where=bend < 0.0)
        points = _smooth(points + np.clip(shift, -p, p)[:, None] * normal, closed, p)
    return points


def _extend(points, floor, p, radius_mm):
    """An open dense line carried on past both ends, each at the curvature it has near that end
    (a straight line goes on straight, an arc as that arc), as far as the floor under it goes
    and half of ``radius_mm`` further, ``4 radius_mm`` at most: frames with nothing to remove are
    dropped later, but an extension must not run on into another part of the region.

    The last ``radius_mm / 2`` at each end is replaced first (a skeleton bends towards the
    corners where its band ends); the curvature is fitted over the next ``radius_mm`` (a third
    of the line at most). Where the heading there does not turn steadily (the fit is off by
    more than ``_STEADY_TURN_DEG``), the line goes on straight, so that a line that wiggles is
    not sent off by its last wiggle; and no extension turns by more than ``_EXTENSION_TURN_DEG``.
    """
    step = p / _SAMPLES_PER_PIXEL
    fitted = int(np.ceil(radius_mm / step))
    trim = min(fitted // 2, (len(points) - 2) // 3)
    points = points[trim:len(points) - trim]
    count = int(np.ceil(4.0 * radius_mm / step))
    span = max(1, min(fitted, (len(points) - 1) // 3))
    most = np.deg2rad(_EXTENSION_TURN_DEG) / count
    beyond = int(np.ceil(0.5 * radius_mm / step))

    def onwards(line):
        t = _tangents(line[-span - 1:], False)
        heading = np.unwrap(np.arctan2(t[:, 1], t[:, 0]))
        along = np.arange(-span, 1)
        turn, start = np.polyfit(along, heading, 1)   # rad per step, rad at the end
        if np.sqrt(np.mean((heading - start - turn * along) ** 2)) > np.deg2rad(_STEADY_TURN_DEG):
            turn, start = 0.0, float(np.mean(heading))
        angles = start + np.clip(turn, -most, most) * np.arange(1, count + 1)
        ahead = line[-1] + np.cumsum(step * np.column_stack([np.cos(angles), np.sin(angles)]), axis=0)
        under = ndimage.map_coordinates(floor, [ahead[:, 1] / p - 0.5, ahead[:, 0] / p - 0.5], order=1, cval=0.0)
        gaps = np.flatnonzero(under <= 0.0)
        return ahead[:int(gaps[0]) + beyond if gaps.size else count]

    return np.vstack([onwards(points[::-1])[::-1], points, onwards(points)])


def offset_line(points, closed, distance_mm, tree, p):
    """The line moved ``distance_mm`` along its left normal (negative: right), in the pieces that stay
    that far from every centre line (a tight bend folds its inner offset over; a neighbouring
    valley takes over half way to it): ``(points, closed)`` each."""
    t = _tangents(points, closed)
    moved = points + distance_mm * np.column_stack([-t[:, 1], t[:, 0]])
    bound = abs(distance_mm) - 0.5 * p
    keep = tree.query(moved, distance_upper_bound=bound)[0] >= bound   # farther than the bound: inf, kept
    if keep.all():
        return [(moved, closed)]
    if closed:   # start the pieces where the loop leaves the kept stretch
        first = int(np.flatnonzero(~keep)[0])
        moved, keep = np.roll(moved, -first, axis=0), np.roll(keep, -first)
    runs = np.split(np.arange(keep.size), np.flatnonzero(np.diff(keep)) + 1)
    return [(moved[run], False) for run in runs if keep[run[0]] and run.size >= 2]


def start_across_the_grain(points, grain_direction_deg):
    """A loop started where its heading crosses across the grain (where it must be split anyway)."""
    t = _tangents(points, True)
    forward = t[:, 0] * np.cos(np.deg2rad(grain_direction_deg)) + t[:, 1] * np.sin(np.deg2rad(grain_direction_deg)) >= 0
    turns = np.flatnonzero(forward != np.roll(forward, 1))
    return np.roll(points, -int(turns[0]), axis=0) if turns.size else points


def chord_frames(points, closed, spacing):
    """Frames along a dense polyline, each ``spacing`` (a chord) from the one before, from its start;
    and the polyline's heading at each (rad), both of shape (n,)."""
    if closed:
        points = np.vstack([points, points[:1]])
    t = _tangents(points, False)
    frames, headings = [points[0]], [np.arctan2(t[0, 1], t[0, 0])]
    i = 0
    while True:
        here = frames[-1]
        distance = np.hypot(*(points[i:] - here).T)
        beyond = np.flatnonzero(distance >= spacing)
        if not beyond.size:
            break
        j = i + int(beyond[0])
        a, b = points[j - 1], points[j]
        # The point a + u (b - a), u in [0, 1], at exactly ``spacing`` from here.
        d, e = b - a, a - here
        qa, qb, qc = d @ d, 2.0 * d @ e, e @ e - spacing * spacing
        u = (-qb + np.sqrt(max(qb * qb - 4 * qa * qc, 0.0))) / (2 * qa) if qa > 0 else 1.0
        frames.append(a + np.clip(u, 0.0, 1.0) * d)
        headings.append(np.arctan2(d[1], d[0]))
        i = j
    return np.array(frames), np.array(headings)
