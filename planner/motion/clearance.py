"""How low the tool goes on a joint move: the straight line in joint space, sampled densely with
forward kinematics.

A MoveJ brings all axes to their destination at the same time (ABB's MoveJ; ruckig's
phase-synchronised moves do the same), so its joint path is the straight line between its ends,
and the tool bows off the straight line in space between them: a wrist turning half round swings
the edge through an arc as wide as the tool is long. Each sample places four points of the tool
in the board frame: the TCP, the two wing tips of the edge (``width_mm / 2`` either side of it
along the TCP's y axis, ``wing_depth_mm`` along its x axis, out of the flute) and the flange
centre. The shaft and the holder run straight from the flange to the edge, so their lowest point
is one of those ends; their thickness is not modelled, which the margin asked of a move covers.
"""

from dataclasses import dataclass

import numpy as np

from robot_model.irb1600 import Robot
from robot_model.tool import GougeTool
from robot_model.workobject import WorkObject

MAX_JOINT_STEP_DEG = 0.5
"""Largest move of any joint between samples (degrees). At the arm's full reach plus the tool,
some 1.7 m, that is 15 mm of travel, over which the tool's path bends little enough that the
lowest point between two samples lies well under 1 mm below the lower of them."""
MIN_SAMPLES = 32
TOOL_POINTS = ("TCP", "left wing tip", "right wing tip", "flange")


@dataclass(frozen=True)
class Clearance:
    """The lowest point of the tool on one joint move.

    Attributes
    ----------
    lowest_mm : float
        Its height over the board's top (mm, board frame z); negative is inside the board's top.
    point : str
        Which point of the tool (one of ``TOOL_POINTS``).
    fraction : float
        Where along the move, 0 at its start to 1 at its end.
    samples : int
        How many joint configurations were placed, both ends included.
    """

    lowest_mm: float
    point: str
    fraction: float
    samples: int

    def describe(self) -> str:
        """``'the TCP down to 12.3 mm, 40 % of the way'`` for messages."""
        return f"the {self.point} down to {self.lowest_mm:.1f} mm, {self.fraction:.0%} of the way"


def tool_points_flange_m(tool: GougeTool) -> np.ndarray:
    """The points of ``TOOL_POINTS`` in the flange frame ``tool0``, shape (4, 3) in m."""
    tcp = tool.flange_to_tcp()
    half, back = tool.gouge.width_mm / 2000.0, tool.gouge.wing_depth_mm / 1000.0
    in_tcp = np.array([[0.0, 0.0, 0.0], [back, -half, 0.0], [back, half, 0.0]])
    return np.vstack([in_tcp @ tcp.rotation.T + tcp.translation, np.zeros(3)])


def joint_line(q_from_rad, q_to_rad, max_step_deg: float = MAX_JOINT_STEP_DEG) -> np.ndarray:
    """Joint angles along the straight line from ``q_from_rad`` to ``q_to_rad``, shape (K, 6) in rad:
    both ends, at least ``MIN_SAMPLES`` intervals, no joint moving more than ``max_step_deg`` between samples.

    Examples
    --------
    >>> joint_line(np.zeros(6), np.radians([90.0, 0, 0, 0, 0, 0])).shape
    (181, 6)
    """
    q_from, q_to = np.asarray(q_from_rad, dtype=float), np.asarray(q_to_rad, dtype=float)
    widest_deg = float(np.degrees(np.abs(q_to - q_from).max()))
    intervals = max(MIN_SAMPLES, int(np.ceil(widest_deg / max_step_deg)))
    return q_from + np.linspace(0.0, 1.0, intervals + 1)[:, None] * (q_to - q_from)


def tool_heights_mm(robot: Robot, tool: GougeTool, workobject: WorkObject, q_rad) -> np.ndarray:
    """Height over the board's top of each point of ``TOOL_POINTS``, shape (K, 4) in mm, for joint
    angles ``q_rad``, shape (K, 6)."""
    points = tool_points_flange_m(tool)
    board = workobject.pose()
    up = board.rotation[:, 2]                      # the board's z axis in the base frame
    rotations, positions = robot.flange_poses(q_rad)
    heights = np.einsum("i,kij,pj->kp", up, rotations, points) + ((positions - board.translation) @ up)[:, None]
    return heights * 1000.0


def joint_move_clearance(robot: Robot, tool: GougeTool, workobject: WorkObject, q_from_rad, q_to_rad,
                         max_step_deg: float = MAX_JOINT_STEP_DEG) -> Clearance:
    """The lowest point of the tool on the joint move from ``q_from_rad`` to ``q_to_rad``, shape (6,).

    Examples
    --------
    >>> from robot_model import BoardFrames, InverseKinematics
    >>> robot = Robot.load("irb1600-10-1.45")
    >>> up = BoardFrames([100.0, 150.0], 100.0, 0.0, 30.0, -20.0).tcp_targets(WorkObject())
    >>> q = InverseKinematics(robot).solve(up).q_rad
    >>> clearance = joint_move_clearance(robot, GougeTool(), WorkObject(), q[0], q[1])
    >>> clearance.point, round(clearance.lowest_mm, 1)   # both ends 20 mm up, tool down at 30 deg
    ('TCP', 20.0)
    """
    q = joint_line(q_from_rad, q_to_rad, max_step_deg)
    heights = tool_heights_mm(robot, tool, workobject, q)
    sample, point = np.unravel_index(int(np.argmin(heights)), heights.shape)
    return Clearance(float(heights[sample, point]), TOOL_POINTS[point], sample / (len(q) - 1), len(q))
