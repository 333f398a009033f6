"""Strokes that follow the form: along a region's valley lines, and parallel to them.

A carver cuts a curved groove, a ring or a valley that turns along its length, not in straight
runs across it. For one region of a pass this module finds the valley lines of the form the
pass carves towards there (its floor): the centre lines of the region's deepest band (the pixels
within a quarter of the deepest floor nearby), thinned to a skeleton, traced, smoothed and moved
across onto the middle of the floor. Not the lines of what the pass removes: on a pass after the
first that is the stock the earlier passes left, whose middle is off the groove's wherever they
carved off it. Where that band breaks into pieces shorter than a cut (a row of overlapping
scoops, shallower where one meets the next), the lines run instead along the valleys' bottoms: where
the floor bends across more tightly than along, at its deepest across, found between pixels.
Strokes are laid along them: one stroke per line where that reaches every pixel of the region (a
groove of the gouge's own section takes one), each asked for the pixels nearer it than any other
line (so that a valley beside it does not set its depth), and lines offset to either
side as well, at most a stepover apart (on odd passes half a spacing out of step, so that they
run over the ridges the pass before left); a judge chooses between the two and the straight runs.

Frames sit ``frame_spacing_mm`` apart along the path (as chords), each with its own heading (the
path's tangent there); a frame is kept where its band has something to remove. A path whose
heading would turn against the grain is split at that frame and the piece after it reversed,
so that every frame cuts with or across the grain (grain angle <= 90 deg); a piece that comes out
shorter than ``min_cut_mm`` is kept and noted. The depths per frame are those of the straight
layout (:func:`targets.laid_stroke.band_depths`).
"""

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from targets.laid_stroke import LaidStroke, band_depths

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
_ACROSS_DEG = 1.0
"""A heading this close to across the grain is taken as across it (deg)."""
_EXTENSION_TURN_DEG = 30.0
"""The most a valley line turns where it is carried on past its ends (deg)."""
_STEADY_TURN_DEG = 2.0
"""A line's heading near its end that strays further than this from a steady turn: it wiggles."""


@dataclass(frozen=True)
class FormLayout:
    """One way of laying a region out along its form, and what the form forced.

    Attributes
    ----------
    lines : str
        ``"valley"`` (one stroke along each valley line) or ``"offset"`` (lines either side of
        them too, a stepover apart at most).
    strokes : tuple of LaidStroke
        Per-frame headings and grain angles (arrays of shape (n_frames,)).
    notes : tuple of (str, str)
        ``(stroke name, reason)`` for each piece a turn across the grain left shorter than
        ``min_cut_mm``; the reason starts with ``"short:"``.
    """

    lines: str
    strokes: tuple = ()
    notes: tuple = ()


def form_layouts(target, current, floor, rows, cols, stepover_mm, index, number, gouge, settings) -> tuple:
    """Strokes along the valley lines of one region of a pass, and strokes parallel to them.

    Parameters
    ----------
    target, current : Heightfield
        What is to be carved, and what is removed so far.
    floor : ndarray, shape of the grid
        The depth this pass reaches at each pixel (mm).
    rows, cols : ndarray of int, shape (n_pixels,)
        The region's pixels.
    stepover_mm : float
        The largest distance between neighbouring lines.
    index, number : int
        The pass, and the number of the region's first stroke (``p{index}-c{number:04d}``).
    gouge : Gouge
    settings : LayoutSettings

    Returns
    -------
    tuple of FormLayout
        The ``"valley"`` layout (one stroke per line, every pixel of the region in its band;
        only where nine in ten of its pixels lie within the gouge's half width of a line), then
        the ``"offset"`` one; empty
        where the region has no valley line ``min_cut_mm`` long, of its deepest band or of its bottoms
        (a dish, whose deepest band is one point; a leftover a stroke or two long). A judge
        chooses between them (``targets.layout``).

    Examples
    --------
    >>> import numpy as np
    >>> from robot_model.gouge import DEFAULT_GOUGE
    >>> from targets.board import Board
    >>> from targets.carving import Stroke, carve
    >>> from targets.heightfield import Heightfield
    >>> from targets.layout import LayoutSettings
    >>> theta = np.linspace(-0.4 * np.pi, 0.4 * np.pi, 90)
    >>> arc = Stroke.of_gouge(60 + 50 * np.cos(theta), 60 + 50 * np.sin(theta), np.full(90, 2.0), DEFAULT_GOUGE)
    >>> target = carve(Heightfield.flat(Board(140, 120, 40), 1.0), [arc])
    >>> current = target.with_depth(np.zeros(target.shape))
    >>> rows, cols = np.nonzero(target.depth_mm > 0.2)
    >>> valley, offset = form_layouts(target, current, target.depth_mm, rows, cols, 7.9, 0, 1, DEFAULT_GOUGE,
    ...                               LayoutSettings())
    >>> len(valley.strokes), [float(s.grain_angles_deg.max()) <= 90.0 for s in valley.strokes]
    (2, [True, True])
    """
    p = target.pixel_mm
    if np.hypot(np.ptp(rows) + 1, np.ptp(cols) + 1) * p < settings.min_cut_mm:
        return ()   # too small to hold a valley line min_cut_mm long
    region = np.zeros(target.shape, dtype=bool)
    region[rows, cols] = True
    wanted = np.where(region, floor, current.depth_mm)   # this region's floor; the rest asks for nothing
    # The lines follow the form the pass carves towards, not what the passes before it left: a
    # roughing pass leaves a shell whose thickness carries its own errors (thicker on the side its
    # line ran off, lumps where a stroke was split or trimmed), and the middle of that shell is not
    # the middle of the groove. On a first pass the two are the same.
    lines = _valley_lines(np.where(region, floor, 0.0), region, rows, cols, p, gouge.radius_mm)
    if not lines or max(length for _, _, length in lines) < settings.min_cut_mm:
        # The deepest band breaks a valley whose floor rises and falls along it (a row of scoops
        # that overlap) into pieces shorter than a cut; its bottom line runs on through them.
        lines = _valley_lines(np.where(region, floor, 0.0), region, rows, cols, p, gouge.radius_mm, bottoms=True)
    if not lines or max(length for _, _, length in lines) < settings.min_cut_mm:
        return ()   # no form to follow: a dish, a leftover a stroke or two long
    centres = [(points, closed) for points, closed, _ in lines]
    tree = cKDTree(np.concatenate([points for points, _ in centres]))
    distance, nearest = tree.query(np.column_stack([(cols + 0.5) * p, (rows + 0.5) * p]))
    reach = float(distance.max()) + 0.5 * p
    lay = _Laying(target, current, wanted, gouge, settings, index, number)
    layouts = []
    if 2.0 * np.percentile(distance, 90) <= gouge.width_mm:   # wider, one stroke per line reaches too little
        # Each pixel is the work of the line nearest it: a band as wide as the farthest pixel from any
        # line reaches, beside a line, into the next line's valley, and would cut this one as deep as that.
        owner = np.repeat(np.arange(len(centres)), [len(points) for points, _ in centres])[nearest]
        layouts.append(lay.layout("valley", [lay.frames(points, closed, 2.0 * reach, _own(wanted, current, rows[mine],
                                                                                         cols[mine]))
                                             for k, (points, closed) in enumerate(centres)
                                             for mine in [owner == k]]))
    phase = 0.5 * (index % 2)
    n_lines = max(1, int(np.ceil(reach / stepover_mm - 0.5 + phase - 1e-9)))
    spacing = reach / (n_lines + 0.5 - phase)
    offsets = (np.arange(n_lines + 1) + phase) * spacing
    paths = []
    for points, closed in centres:
        if phase == 0:
            paths.append(lay.frames(points, closed, spacing))
        for offset in offsets[(offsets > 0) & (offsets < reach)]:
            for side in (1.0, -1.0):
                paths += [lay.frames(q, c, spacing) for q, c in _offset(points, closed, side * offset, tree, p)]
    return tuple(layouts) + (lay.layout("offset", paths),)


def _own(wanted, current, rows, cols):
    """``wanted`` at the pixels ``rows, cols`` and what is removed so far elsewhere (asking for nothing)."""
    own = current.depth_mm.copy()
    own[rows, cols] = wanted[rows, cols]
    return own


@dataclass(frozen=True)
class _PathFrames:
    """Frames every ``frame_spacing_mm`` along one path, with what their bands ask for."""

    xy: np.ndarray          # (n, 2) mm
    heading: np.ndarray     # (n,) rad, the path's tangent
    band_mm: float
    needed: np.ndarray
    limit: np.ndarray
    wanted: np.ndarray | None = None   # what its band asks for, where not the region's floor


class _Laying:
    """Frames along paths, and the strokes they make, for one region of a pass."""

    def __init__(self, target, current, wanted, gouge, settings, index, number):
        self.target, self.current, self.wanted = target, current, wanted
        self.gouge, self.settings, self.index, self.number = gouge, settings, index, number

    def depths(self, xy, heading, band_mm, wanted=None):
        return band_depths(self.target, self.current, self.wanted if wanted is None else wanted, xy[:, 0], xy[:, 1],
                           heading, band_mm, self.gouge, self.settings)

    def frames(self, points, closed, band_mm, wanted=None) -> _PathFrames:
        """Frames along a path whose band asks for ``wanted`` (the region's floor where None)."""
        if closed:
            points = _start_across_the_grain(points, self.target.board.grain_direction_deg)
        xy, heading = _chord_frames(points, closed, self.settings.frame_spacing_mm)
        return _PathFrames(xy, heading, band_mm, *self.depths(xy, heading, band_mm, wanted), wanted)

    def layout(self, lines, paths) -> FormLayout:
        strokes, notes = [], []
        board = self.target.board
        for path in paths:
            # A path recentred or carried on past a region at the board's edge may leave the board (by up to a
            # pixel): a frame there cuts air, or the bench, and contract 2 refuses it.
            x, y = path.xy[:, 0], path.xy[:, 1]
            on_board = (x >= 0.0) & (x <= board.length_mm) & (y >= 0.0) & (y <= board.width_mm)
            working = (path.needed > 0.0) & on_board
            for run in np.split(np.arange(working.size), np.flatnonzero(np.diff(working)) + 1):
                if not working[run[0]]:
                    continue
                pieces, heading = _with_the_grain(path.heading[run], self.target.board)
                for piece, reverse in pieces:
                    frames = piece[::-1] if reverse else piece
                    stroke = self._stroke(path, run[frames], heading[frames] + (np.pi if reverse else 0.0),
                                          len(strokes))
                    if len(pieces) > 1 and stroke.target_length_mm < self.settings.min_cut_mm:
                        notes.append((stroke.name, f"short: {stroke.name} is {stroke.target_length_mm:.0f} mm "
                                                   f"long, under min_cut_mm {self.settings.min_cut_mm:g} mm: its path "
                                                   f"turns across the grain there and is cut the other way on"))
                    strokes.append(stroke)
        return FormLayout(lines, tuple(strokes), tuple(notes))

    def _stroke(self, path, frames, heading, k) -> LaidStroke:
        """The stroke through ``frames`` of ``path``, in that order, at ``heading`` (rad) each."""
        settings, board = self.settings, self.target.board
        x, y = path.xy[frames, 0], path.xy[frames, 1]
        half = 0.5 * settings.frame_spacing_mm
        ends = np.array([[x[0] - half * np.cos(heading[0]), y[0] - half * np.sin(heading[0])],
                         [x[-1] + half * np.cos(heading[-1]), y[-1] + half * np.sin(heading[-1])]])
        end_needed, end_limit = self.depths(ends, heading[[0, -1]], path.band_mm, path.wanted)
        allowance = settings.sparse_overcut_mm
        depth = np.minimum(path.needed[frames], path.limit[frames] + allowance)
        heading_deg = np.mod(np.rad2deg(heading), 360.0)
        return LaidStroke(
            name=f"p{self.index}-c{self.number + k:04d}", pass_index=self.index, heading_deg=heading_deg,
            grain_angle_deg=np.asarray(board.grain_angle_deg(heading_deg), float), x_mm=x, y_mm=y,
            s_mm=(np.arange(frames.size) + 0.5) * settings.frame_spacing_mm, surface_mm=self.current.depth_at(x, y),
            depth_mm=depth, limit_depth_mm=path.limit[frames], width_mm=self.gouge.width_at_depth(depth),
            end_depths_mm=np.minimum(end_needed, end_limit + allowance))


def _with_the_grain(heading_rad, board):
    """``(frames, reverse)`` pieces of a run, and its headings (rad, shape (n,)).

    The run is split wherever its heading turns past across the grain; each piece is cut
    forwards where its heading goes with the grain, else backwards. A frame within
    ``_ACROSS_DEG`` of across the grain goes with the piece it lies in, its heading set exactly
    across in that piece's sense, so that a path running straight across the grain is not cut
    into pieces by the last fraction of a degree its smoothing leaves.
    """
    grain = board.grain_angle_deg(np.rad2deg(heading_rad))
    sense = np.where(grain < 90.0 - _ACROSS_DEG, 1, np.where(grain > 90.0 + _ACROSS_DEG, -1, 0))
    known = np.flatnonzero(sense)
    if known.size == 0:
        sense[:] = 1
    else:   # each across frame takes the sense of the frame before it that has one (the first: after)
        sense = sense[known[np.clip(np.searchsorted(known, np.arange(sense.size), side="right") - 1, 0, None)]]
    across = np.abs(grain - 90.0) <= _ACROSS_DEG
    grain_rad = np.deg2rad(board.grain_direction_deg)
    side = np.sign(np.sin(heading_rad - grain_rad))   # which way across: left or right of the grain
    heading = np.where(across, grain_rad + side * np.pi / 2, heading_rad)
    cuts = np.flatnonzero(np.diff(sense)) + 1
    return [(piece, bool(sense[piece[0]] < 0)) for piece in np.split(np.arange(sense.size), cuts)], heading


def _valley_lines(floor, region, rows, cols, p, radius_mm, bottoms=False):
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


def _offset(points, closed, distance_mm, tree, p):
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


def _start_across_the_grain(points, grain_direction_deg):
    """A loop started where its heading crosses across the grain (where it must be split anyway)."""
    t = _tangents(points, True)
    forward = t[:, 0] * np.cos(np.deg2rad(grain_direction_deg)) + t[:, 1] * np.sin(np.deg2rad(grain_direction_deg)) >= 0
    turns = np.flatnonzero(forward != np.roll(forward, 1))
    return np.roll(points, -int(turns[0]), axis=0) if turns.size else points


def _chord_frames(points, closed, spacing):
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
