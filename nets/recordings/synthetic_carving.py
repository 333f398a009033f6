"""The strokes of a synthetic recording carved on the virtual workshop, and the board they leave.

Each stroke is sent to the workshop as dense frames (every ``spacing_mm`` of its path), with
the carver's angle, feed and held depth at each; the workshop answers with the groove's true
depth and width there, the cutting force, and the carved length (simulated). The board's
removal heightfield is then drawn groove by groove: across the path at each point, the
circular arc through the groove's bottom (its depth) and its two edges at the surface (its
width). Without tear-out that arc is the gouge's own section (radius ``R``: the chord of a
segment of height ``d`` is ``2 sqrt(2 R d - d^2)``); tear-out, deeper and wider, flattens or
steepens it as it does the groove.
"""

import numpy as np

from nets.recordings.removal_field import RemovalField
from nets.recordings.synthetic_strokes import Stroke
from nets.workshop.commands import FrameCommands
from nets.workshop.physics import FrameOutcomes
from nets.workshop.workshop import Workshop
from robot_model.tolerances import TOLERANCES


def carve_strokes(strokes: list[Stroke], tremors: list, workshop: Workshop, grain_direction_deg: float,
                  board_index: int = 0, spacing_mm: float = 1.0) -> tuple[FrameCommands, FrameOutcomes]:
    """The workshop's true outcome of every stroke at frames ``spacing_mm`` apart.

    Parameters
    ----------
    strokes : list of Stroke
    tremors : list of (s_mm, tremor_deg)
        Each stroke's tremor (from :func:`~nets.recordings.synthetic_strokes.stroke_motion`).
    workshop : Workshop
    grain_direction_deg : float
        The board's grain direction (deg from x).
    board_index : int
        Which of the workshop's boards is carved.
    spacing_mm : float
    """
    parts = []
    for k, (stroke, (grid, tremor)) in enumerate(zip(strokes, tremors)):
        s = (np.arange(int(np.floor(stroke.length_mm / spacing_mm))) + 0.5) * spacing_mm
        xy = stroke.point(s)
        parts.append(dict(cut=np.full(s.size, k), s_mm=s, tool_angle_deg=stroke.angle(s, np.interp(s, grid, tremor)),
                          grain_angle_deg=np.full(s.size, stroke.grain_angle_deg), feed_mm_s=stroke.feed(s),
                          target_depth_mm=stroke.target_depth(s), target_length_mm=np.full(s.size, stroke.length_mm),
                          x_mm=xy[:, 0], y_mm=xy[:, 1], board=np.full(s.size, board_index)))
    commands = FrameCommands(**{name: np.concatenate([part[name] for part in parts]) for name in parts[0]})
    return commands, workshop.carve(commands, grain_direction_deg)


def removal_heightfield(strokes: list[Stroke], cut: np.ndarray, s_mm: np.ndarray, depth_mm: np.ndarray,
                        width_mm: np.ndarray, board_length_mm: float, board_width_mm: float,
                        pixel_mm: float) -> RemovalField:
    """The carved board: every stroke's groove drawn on a removal field (contract 3 layout).

    Parameters
    ----------
    strokes : list of Stroke
    cut, s_mm, depth_mm, width_mm : ndarray, shape (n,)
        The workshop's frames: which stroke, where along it (mm), and the groove's true depth
        and width there (mm).
    board_length_mm, board_width_mm, pixel_mm : float

    Examples
    --------
    A 2 mm deep, 12 mm wide groove is a 10 mm gouge's section:

    >>> stroke = Stroke(20.0, 20.25, 0.0, 0.0, 40.0, 2.0, 26.0, 20.0, 0.15, 4.0, 8.0, 3.0, 0.25)
    >>> s = np.array([10.0, 20.0, 30.0])
    >>> field = removal_heightfield([stroke], np.zeros(3), s, np.full(3, 2.0), np.full(3, 12.0), 80.0, 40.0, 0.5)
    >>> [round(float(v), 6) for v in field.sample(np.array([40.0, 40.0]), np.array([20.25, 26.25]))]
    [2.0, 0.0]
    >>> bool(np.isclose(field.sample(np.array([40.0]), np.array([23.25]))[0], 2.0 - 10.0 + np.sqrt(91.0)))
    True
    """
    field = np.zeros((int(round(board_width_mm / pixel_mm)), int(round(board_length_mm / pixel_mm))))
    x, y = np.meshgrid((np.arange(field.shape[1]) + 0.5) * pixel_mm, (np.arange(field.shape[0]) + 0.5) * pixel_mm)
    for k, stroke in enumerate(strokes):
        rows = cut == k
        s, depth, width = groove_profile(stroke, s_mm[rows], depth_mm[rows], width_mm[rows])
        along = (x - stroke.start_x_mm) * stroke.direction[0] + (y - stroke.start_y_mm) * stroke.direction[1]
        across = -(x - stroke.start_x_mm) * stroke.direction[1] + (y - stroke.start_y_mm) * stroke.direction[0]
        d = np.interp(along, s, depth, left=0.0, right=0.0)
        w = np.interp(along, s, width, left=0.0, right=0.0)
        field = np.maximum(field, _arc_section(d, w, across))
    return RemovalField(field, pixel_mm)


def groove_profile(stroke: Stroke, s_mm: np.ndarray, depth_mm: np.ndarray, width_mm: np.ndarray):
    """A groove's depth and width along its path, closed at both ends of the stroke (mm)."""
    return (np.r_[0.0, s_mm, stroke.length_mm], np.r_[0.0, depth_mm, 0.0], np.r_[0.0, width_mm, 0.0])


def carved_length_mm(stroke: Stroke, s_mm: np.ndarray, depth_mm: np.ndarray) -> float:
    """The length along the path over which the groove is deeper than a scan resolves (mm).

    The ends are where the depth profile, linear between frames, crosses the threshold.
    """
    s, depth, _ = groove_profile(stroke, s_mm, depth_mm, depth_mm)
    above = depth > TOLERANCES.removal_depth_mm
    if not above.any():
        return 0.0
    first, last = int(np.argmax(above)), int(above.size - 1 - np.argmax(above[::-1]))
    crossing = lambda i, j: s[i] + (TOLERANCES.removal_depth_mm - depth[i]) / (depth[j] - depth[i]) * (s[j] - s[i])
    return float(crossing(last + 1, last) - crossing(first - 1, first))


def _arc_section(depth, width, across):
    """Removal at ``across`` mm from the path of a circular-arc groove of the given depth and width."""
    half = 0.5 * width
    with np.errstate(invalid="ignore", divide="ignore"):
        # The circle through the bottom (0, -d) and the edges (+-w/2, 0); past a semicircle, walls.
        radius = np.where(depth < half, (half**2 + depth**2) / (2.0 * np.maximum(depth, 1e-12)), half)
        floor = np.where(depth < half, depth - radius, depth - half)
        removal = floor + np.sqrt(np.maximum(radius**2 - across**2, 0.0))
    return np.where((np.abs(across) < half) & (depth > 0), np.maximum(removal, 0.0), 0.0)
