"""A craftsman's strokes for synthetic recordings: what the carver chooses and how the tool moves.

The carver is the human session's (:class:`nets.workshop.sessions.SkilledCarver`), drawn
continuously along each stroke rather than at a few frames: depth and feed eased off across
and against the grain, a tool angle that rides the bevel (raised to enter, lowered over the
last part to leave, with a tremor correlated along the travel), and a feed that swells in
the middle. The carver holds the edge at the stroke's depth and lifts it out over the last
``exit_fraction`` of the stroke; where the edge then really goes (its entry, the bevel
steering it deeper or shallower) the workshop says, and the tool follows.

Between strokes the tool lifts, travels in the air and pauses, so that a recording holds
everything a real take does: approach, cut, exit, travel. All of it is simulated.
"""

from dataclasses import dataclass

import numpy as np

from nets.errors import NetsError
from nets.workshop.sessions import SkilledCarver
from robot_model.gouge import DEFAULT_GOUGE, Gouge

_EDGE_MARGIN_MM = 12.0       # a groove's half width and a little, kept clear of the board's edges
_CLEARANCE_MM = 24.0         # between the paths of two strokes: two half widths and a little
_PLACEMENT_TRIES = 2000
_APPROACH_MM = 8.0           # the edge glides in over this much travel, from this height
_APPROACH_HEIGHT_MM = 4.0
_TRAVEL_HEIGHT_MM = 20.0
_TRAVEL_S = 1.5
_PAUSE_S = 0.3
_STEP_S = 0.001              # the motion's own time step, finer than any instrument's


@dataclass(frozen=True)
class Stroke:
    """One straight stroke as the carver means it (board frame, mm, deg, mm/s)."""

    start_x_mm: float
    start_y_mm: float
    heading_deg: float
    grain_angle_deg: float
    length_mm: float
    depth_mm: float
    base_angle_deg: float
    feed_mm_s: float
    exit_fraction: float
    entry_raise_deg: float
    entry_settle_mm: float
    exit_lower_deg: float
    feed_swell: float

    @property
    def direction(self) -> np.ndarray:
        h = np.deg2rad(self.heading_deg)
        return np.array([np.cos(h), np.sin(h)])

    def point(self, s_mm) -> np.ndarray:
        """Board-plane points at arc lengths ``s_mm``: shape (n, 2), or (2,) for one."""
        return np.array([self.start_x_mm, self.start_y_mm]) + np.multiply.outer(s_mm, self.direction)

    def feed(self, s_mm):
        """The carver's feed along the stroke (mm/s)."""
        swell = np.sin(np.pi * np.asarray(s_mm) / self.length_mm)
        return self.feed_mm_s * (1.0 - self.feed_swell + self.feed_swell * swell)

    def angle(self, s_mm, tremor_deg=0.0):
        """The tool angle along the stroke (deg), before the tremor is added."""
        s = np.asarray(s_mm)
        ramp = _smoothstep((s / self.length_mm - (1.0 - self.exit_fraction)) / self.exit_fraction)
        return np.clip(self.base_angle_deg + self.entry_raise_deg * np.exp(-s / self.entry_settle_mm)
                       - self.exit_lower_deg * ramp + tremor_deg, 0.0, 90.0)

    def target_depth(self, s_mm):
        """The depth the carver holds the edge at, lifted out over the exit (mm)."""
        s = np.asarray(s_mm)
        lifted = _smoothstep((s / self.length_mm - (1.0 - self.exit_fraction)) / self.exit_fraction)
        return self.depth_mm * (1.0 - lifted)



def draw_strokes(n_strokes: int, board_length_mm: float, board_width_mm: float, grain_direction_deg: float,
                 rng: np.random.Generator, carver: SkilledCarver = SkilledCarver(),
                 gouge: Gouge = DEFAULT_GOUGE) -> list[Stroke]:
    """The carver's next ``n_strokes`` strokes, laid on the board so that no two grooves touch.

    Raises
    ------
    NetsError
        When the strokes cannot be placed apart on a board of this size.

    Examples
    --------
    >>> strokes = draw_strokes(3, 300.0, 200.0, 0.0, np.random.default_rng(0))
    >>> len(strokes), all(s.depth_mm > 0 for s in strokes)
    (3, True)
    """
    strokes: list[Stroke] = []
    for _ in range(n_strokes):
        for _ in range(_PLACEMENT_TRIES):
            candidate = _drawn(rng, carver, gouge, grain_direction_deg, board_length_mm, board_width_mm)
            end = candidate.point(candidate.length_mm)
            start = np.array([candidate.start_x_mm, candidate.start_y_mm])
            inside = (min(start[0], end[0]) >= _EDGE_MARGIN_MM and min(start[1], end[1]) >= _EDGE_MARGIN_MM
                      and max(start[0], end[0]) <= board_length_mm - _EDGE_MARGIN_MM
                      and max(start[1], end[1]) <= board_width_mm - _EDGE_MARGIN_MM)
            if inside and all(_segment_distance(start, end, s.point(0.0), s.point(s.length_mm)) >= _CLEARANCE_MM
                              for s in strokes):
                strokes.append(candidate)
                break
        else:
            raise NetsError(f"cannot lay {n_strokes} strokes apart on a {board_length_mm:g} x {board_width_mm:g} mm "
                            "board; use a bigger board, fewer or shorter strokes")
    return strokes


def _drawn(rng, carver: SkilledCarver, gouge: Gouge, grain_direction_deg: float, board_length_mm: float,
           board_width_mm: float) -> Stroke:
    """One stroke as the carver chooses it, started anywhere on the board (placement is checked after)."""
    grain = rng.uniform(0.0, 180.0)
    g = np.deg2rad(grain)
    ease = 1.0 - carver.across_ease * np.sin(g) ** 2 - carver.against_ease * max(0.0, -np.cos(g))
    heading = grain_direction_deg + grain * rng.choice([-1.0, 1.0])
    return Stroke(start_x_mm=float(rng.uniform(0.0, board_length_mm)),
                  start_y_mm=float(rng.uniform(0.0, board_width_mm)),
                  heading_deg=float(heading), grain_angle_deg=float(grain),
                  length_mm=float(rng.uniform(*carver.length_range_mm)),
                  depth_mm=float(rng.uniform(*carver.depth_range_mm) * ease),
                  base_angle_deg=float(gouge.bevel_deg + rng.uniform(*carver.clearance_range_deg)),
                  feed_mm_s=float(rng.uniform(*carver.feed_range_mm_s) * (0.5 + 0.5 * ease)),
                  exit_fraction=carver.exit_fraction, entry_raise_deg=carver.entry_raise_deg,
                  entry_settle_mm=carver.entry_settle_mm, exit_lower_deg=carver.exit_lower_deg,
                  feed_swell=carver.feed_swell)


@dataclass(frozen=True, eq=False)
class ToolMotion:
    """The tool's true motion through a take, on a fine time grid (board frame).

    Attributes
    ----------
    time_s : ndarray, shape (m,)
        Evenly spaced, 1 ms apart, from 0.
    tip_mm : ndarray, shape (m, 3)
        The edge's middle (mm).
    heading_deg, tool_angle_deg : ndarray, shape (m,)
        The shaft's heading and its angle to the surface (deg).
    stroke : ndarray of int, shape (m,)
        Which stroke the edge is on (from its approach to its retreat), -1 in between.
    s_mm : ndarray, shape (m,)
        Arc length along the stroke (mm; negative on the approach, NaN off a stroke).
    cutting : ndarray of bool, shape (m,)
        The edge is on its way through the wood (or held there, caught), not approaching
        or leaving it.
    """

    time_s: np.ndarray
    tip_mm: np.ndarray
    heading_deg: np.ndarray
    tool_angle_deg: np.ndarray
    stroke: np.ndarray
    s_mm: np.ndarray
    cutting: np.ndarray

    def at(self, time_s: np.ndarray) -> dict[str, np.ndarray]:
        """Tip, heading, angle and arc length linearly interpolated at the given times."""
        out = {name: np.interp(time_s, self.time_s, getattr(self, name)) for name in ("heading_deg", "tool_angle_deg")}
        out["tip_mm"] = np.column_stack([np.interp(time_s, self.time_s, self.tip_mm[:, k]) for k in range(3)])
        out["s_mm"] = np.interp(time_s, self.time_s, self.s_mm)
        return out


def stroke_tremors(strokes: list[Stroke], rng: np.random.Generator, tremor_deg: float,
                   tremor_correlation_mm: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each stroke's tremor of the tool angle along its path: (s_mm, tremor_deg) arrays, 0.02 mm apart."""
    tremors = []
    for stroke in strokes:
        grid = np.linspace(0.0, stroke.length_mm, int(np.ceil(stroke.length_mm / 0.02)) + 1)
        tremors.append((grid, _correlated(grid, tremor_deg, tremor_correlation_mm, rng)))
    return tremors


def stroke_motion(strokes: list[Stroke], tremors: list, edges: list, stalls: list,
                  stall_hold_s: float = 0.5) -> ToolMotion:
    """The tool's motion through the strokes.

    Parameters
    ----------
    strokes : list of Stroke
    tremors : list of (s_mm, tremor_deg)
        From :func:`stroke_tremors`.
    edges : list of (s_mm, depth_mm)
        For each stroke, the edge's true depth below the surface along its path (mm), from
        the workshop; the tip goes there.
    stalls : list of float or None
        For each stroke, the arc length where its edge caught (mm), or None: there the tool
        stops for ``stall_hold_s`` while the carver pushes, and is then pulled out.
    stall_hold_s : float
    """
    pieces = []
    for k, (stroke, (grid, tremor), edge, stall) in enumerate(zip(strokes, tremors, edges, stalls)):
        cut = _cut(stroke, k, grid, tremor, edge, stall, stall_hold_s)
        pieces += [_held(cut, 0.5 if k == 0 else _PAUSE_S, at_start=True), cut, _held(cut, _PAUSE_S)]
        if k + 1 < len(strokes):
            pieces.append(_travel(cut["tip"][-1], cut["heading"][-1], cut["angle"][-1], strokes[k + 1]))
    pieces.append(_held(pieces[-1], 0.5))
    return _joined(pieces)


def _cut(stroke: Stroke, index: int, grid, tremor, edge, stall, hold_s):
    """One stroke from its approach in the air to its retreat: the edge glides in, cuts, comes out."""
    end_s = stroke.length_mm if stall is None else float(stall)
    cut_grid = grid[grid <= end_s]
    angle = stroke.angle(cut_grid, tremor[:cut_grid.size])
    approach = np.linspace(-_APPROACH_MM, 0.0, 200)
    depth = np.interp(cut_grid, *edge)
    if stall is None:
        # past the end the edge rises on along its path, out of the wood
        retreat = np.linspace(end_s, end_s + _APPROACH_MM, 200)[1:]
        retreat_height = -depth[-1] + (depth[-1] + _APPROACH_HEIGHT_MM) * (retreat - end_s) / _APPROACH_MM
        hold = np.zeros(0)
    else:
        # caught: it stops (the hold), then is pulled straight up out of the wood
        retreat = np.full(199, end_s)
        retreat_height = -depth[-1] + (depth[-1] + _APPROACH_HEIGHT_MM) * np.linspace(0.0, 1.0, 200)[1:]
        hold = np.linspace(0.0, hold_s, int(round(hold_s / _STEP_S)) + 1)[1:]
    s = np.r_[approach, cut_grid[1:], np.full(hold.size, end_s), retreat]
    height = np.r_[_APPROACH_HEIGHT_MM * -approach / _APPROACH_MM, -depth[1:], np.full(hold.size, -depth[-1]),
                   retreat_height]
    speed = np.r_[np.full(approach.size, stroke.feed(0.0)), stroke.feed(cut_grid[1:])]
    pace = 1.0 / speed
    travel = np.r_[0.0, np.cumsum(0.5 * (pace[1:] + pace[:-1]) * np.diff(s[:speed.size]))]
    out_s = 0.3 if stall is not None else _APPROACH_MM / stroke.feed(end_s)
    time = np.r_[travel, travel[-1] + hold, travel[-1] + (hold[-1] if hold.size else 0.0)
                 + np.linspace(0.0, out_s, 200)[1:]]
    xy = stroke.point(s)
    angles = np.r_[np.full(approach.size, angle[0]), angle[1:], np.full(hold.size + retreat.size, angle[-1])]
    cutting = np.r_[np.zeros(approach.size, bool), np.ones(cut_grid.size - 1 + hold.size, bool),
                    np.zeros(retreat.size, bool)]
    return dict(time=time, tip=np.column_stack([xy, height]), heading=np.full(s.size, stroke.heading_deg),
                angle=angles, stroke=np.full(s.size, index), s=s, cutting=cutting)


def _held(piece, duration_s, at_start=False):
    """The tool held still, off any stroke, where a piece begins (or ends)."""
    n = int(round(duration_s / _STEP_S)) + 1
    k = 0 if at_start else -1
    return dict(time=np.linspace(0.0, duration_s, n), tip=np.repeat(piece["tip"][[k]], n, axis=0),
                heading=np.full(n, piece["heading"][k]), angle=np.full(n, piece["angle"][k]),
                stroke=np.full(n, -1), s=np.full(n, np.nan), cutting=np.zeros(n, bool))


def _travel(start_mm, heading_deg, angle_deg, following):
    """A smooth move in the air from one stroke's retreat to the next one's approach."""
    n = int(round(_TRAVEL_S / _STEP_S)) + 1
    tau = np.linspace(0.0, 1.0, n)
    blend = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)  # minimum jerk
    end = np.r_[following.point(-_APPROACH_MM), _APPROACH_HEIGHT_MM]
    tip = start_mm + np.multiply.outer(blend, end - start_mm)
    tip[:, 2] += (_TRAVEL_HEIGHT_MM - _APPROACH_HEIGHT_MM) * np.sin(np.pi * tau) ** 2
    turn = (following.heading_deg - heading_deg + 180.0) % 360.0 - 180.0
    return dict(time=tau * _TRAVEL_S, tip=tip, heading=heading_deg + blend * turn,
                angle=angle_deg + blend * (following.angle(0.0) - angle_deg), stroke=np.full(n, -1),
                s=np.full(n, np.nan), cutting=np.zeros(n, bool))


def _joined(pieces) -> ToolMotion:
    """The pieces end to end in time, resampled onto one even grid."""
    times, parts = [], {key: [] for key in ("tip", "heading", "angle", "stroke", "s", "cutting")}
    clock = 0.0
    for k, piece in enumerate(pieces):
        keep = slice(1, None) if k else slice(None)
        times.append(clock + piece["time"][keep])
        clock = times[-1][-1]
        for key in parts:
            parts[key].append(piece[key][keep])
    time = np.concatenate(times)
    grid = np.arange(0.0, time[-1], _STEP_S)
    joined = {key: np.concatenate(values) for key, values in parts.items()}
    nearest = np.clip(np.searchsorted(time, grid), 0, time.size - 1)
    return ToolMotion(grid, np.column_stack([np.interp(grid, time, joined["tip"][:, k]) for k in range(3)]),
                      np.interp(grid, time, joined["heading"]), np.interp(grid, time, joined["angle"]),
                      joined["stroke"][nearest], np.interp(grid, time, joined["s"]), joined["cutting"][nearest])


def _correlated(s_mm, sd, correlation_mm, rng):
    """A stationary AR(1) process over arc length, with the given SD and correlation length."""
    rho = np.exp(-np.diff(s_mm, prepend=s_mm[0]) / correlation_mm)
    out = np.empty(s_mm.size)
    previous = rng.normal(0.0, sd)
    white = rng.standard_normal(s_mm.size)
    for k in range(s_mm.size):
        previous = rho[k] * previous + sd * np.sqrt(1.0 - rho[k] ** 2) * white[k]
        out[k] = previous
    return out


def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _segment_distance(a0, a1, b0, b1) -> float:
    """The least distance between two segments in the plane (mm)."""
    def to_segment(p, q0, q1):
        d = q1 - q0
        t = np.clip(np.dot(p - q0, d) / max(np.dot(d, d), 1e-12), 0.0, 1.0)
        return float(np.linalg.norm(p - (q0 + t * d)))

    cross = lambda u, v: u[0] * v[1] - u[1] * v[0]
    da, db = a1 - a0, b1 - b0
    denominator = cross(da, db)
    if abs(denominator) > 1e-12:
        t, u = cross(b0 - a0, db) / denominator, cross(b0 - a0, da) / denominator
        if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
            return 0.0
    return min(to_segment(a0, b0, b1), to_segment(a1, b0, b1), to_segment(b0, a0, a1), to_segment(b1, a0, a1))
