"""Moves through the air, with ruckig: rest to rest in joint space, jerk-limited, time-optimal.

Each cut is entered from a point ``clearance_mm`` above the board's top over its first frame and
left to one over its last, with the tool held at the cut's orientation; the moves of
``transfer.plan_transfer`` join one cut's exit to the next cut's entry. The joints are
phase-synchronised (ruckig's ``Synchronization.Phase``): each follows the same profile, scaled, so
a move is a straight line in joint space. A vertical approach then stays close to the vertical
(within 0.11 mm on the flutes panel, 0.05 mm while in the wood, where time synchronisation left
1.3 mm), but it is no straight line in space: every move is sampled, re-checked against the joint
limits, and a move between cuts whose TCP dips below the board's top is reported.
"""

from dataclasses import dataclass, field

import numpy as np
import ruckig

from planner.motion.limits import LimitCheck, MotionLimits, check_motion, tcp_points_mm
from robot_model.irb1600 import Robot
from robot_model.kinematics import check_frames
from robot_model.tool import GougeTool
from robot_model.workobject import BoardFrames, WorkObject

SAMPLE_S = 1e-3
"""Re-check sample interval for air moves (s): a controller's interpolation cycle is 4 ms or less."""
KINDS = ("approach", "retract", "lift", "transfer", "lower")
BETWEEN_CUTS = ("lift", "transfer", "lower")


@dataclass(frozen=True)
class AirMove:
    """One rest-to-rest move in joint space.

    Attributes
    ----------
    kind : str
        ``approach`` (down into a cut), ``retract`` (up out of it), or between cuts: ``transfer``
        (across), ``lift`` (up to the transfer height) or ``lower`` (down from it).
    cut_id : str
        The cut it serves: the one it enters, leaves, or (a transfer) moves to.
    duration_s : float
        Its time (s); NaN where ruckig found no trajectory.
    margin_used : float
        Fraction by which the limits were lowered to pass the re-check (0 where they held at once).
    check : LimitCheck or None
        The dense re-check of the trajectory timed last.
    lowest_tcp_mm : float
        Lowest TCP height over the board's top along the move (mm, board frame z).
    problems : tuple of str
    trajectory : ruckig.Trajectory or None
        ``trajectory.at_time(t)`` gives position, velocity and acceleration (rad, rad/s, rad/s^2).
    """

    kind: str
    cut_id: str
    duration_s: float
    margin_used: float
    check: LimitCheck | None
    lowest_tcp_mm: float
    problems: tuple = ()
    trajectory: object = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict:
        """The move as JSON-ready values; what a failed or empty move lacks is None."""
        return {"kind": self.kind, "cut": self.cut_id, "duration_s": _json_number(self.duration_s),
                "margin_used": self.margin_used, "lowest_tcp_mm": _json_number(self.lowest_tcp_mm),
                "checked": self.check is not None and self.check.is_success()}


def _json_number(value):
    return float(value) if np.isfinite(value) else None


def rest_to_rest(q_from_rad, q_to_rad, limits: MotionLimits) -> ruckig.Trajectory | None:
    """The time-optimal jerk-limited move from rest at ``q_from_rad`` to rest at ``q_to_rad``, shape (6,).

    None where ruckig reports no trajectory.

    Examples
    --------
    >>> move = rest_to_rest(np.zeros(6), np.full(6, 0.1), MotionLimits.of(Robot.load("irb1600-10-1.45")))
    >>> round(move.duration, 3)
    0.331
    """
    inp = ruckig.InputParameter(6)
    inp.current_position, inp.target_position = list(map(float, q_from_rad)), list(map(float, q_to_rad))
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * 6
    inp.max_velocity, inp.max_acceleration = list(limits.velocity_rad_s), list(limits.acceleration_rad_s2)
    inp.max_jerk = list(limits.jerk_rad_s3)
    inp.synchronization = ruckig.Synchronization.Phase
    trajectory = ruckig.Trajectory(6)
    result = ruckig.Ruckig(6).calculate(inp, trajectory)
    return trajectory if result in (ruckig.Result.Working, ruckig.Result.Finished) else None


def sample(trajectory: ruckig.Trajectory) -> tuple:
    """Times, shape (K,), and joint angles, shape (K, 6), at ``SAMPLE_S`` or closer, both ends included."""
    t = np.linspace(0.0, trajectory.duration, max(4, int(np.ceil(trajectory.duration / SAMPLE_S)) + 1))
    return t, np.array([trajectory.at_time(float(time))[0] for time in t])


def air_move(kind: str, cut_id: str, q_from_rad, q_to_rad, robot: Robot, tool: GougeTool,
             workobject: WorkObject, limits: MotionLimits, margin_step: float, max_margin: float) -> AirMove:
    """Time one move with ruckig and re-check it, lowering the limits by ``margin_step`` until it holds.

    Parameters
    ----------
    kind : str
        One of ``KINDS``.
    cut_id : str
        The cut the move serves, named in its problems.
    q_from_rad, q_to_rad : array_like, shape (6,)
        Joint angles at rest before and after (rad).
    robot, tool, workobject : Robot, GougeTool, WorkObject
        For the TCP's height along the move.
    limits : MotionLimits
        With jerk limits.
    margin_step, max_margin : float
        As ``TimingSettings``'s.
    """
    if np.allclose(q_from_rad, q_to_rad, rtol=0.0, atol=1e-12):   # nothing to move: nothing to check
        return AirMove(kind, cut_id, 0.0, 0.0, LimitCheck(1, {}, ()), float("nan"))
    for step in range(round(max_margin / margin_step) + 1):
        margin = step * margin_step
        trajectory = rest_to_rest(q_from_rad, q_to_rad, limits.scaled(1.0 - margin))
        if trajectory is None:
            return AirMove(kind, cut_id, float("nan"), margin, None, float("nan"),
                           (f"{kind} for cut {cut_id}: ruckig found no trajectory",))
        t, q = sample(trajectory)
        check = check_motion(t, q, limits)
        if check.is_success():
            break
    problems = [f"{kind} for cut {cut_id}: {message}" for message in check.violations]
    lowest = float(tcp_points_mm(robot, tool, workobject, q)[:, 2].min())
    if kind in BETWEEN_CUTS and lowest < 0.0:
        problems.append(f"{kind} to cut {cut_id}: the TCP dips to {lowest:.1f} mm, below the board's top (0 mm)")
    return AirMove(kind, cut_id, float(trajectory.duration), margin, check, lowest, tuple(problems), trajectory)


def clear_of_board(frame, q_seed_rad, robot: Robot, tool: GougeTool, workobject: WorkObject,
                   clearance_mm: float) -> tuple:
    """Joint angles, shape (6,), with the TCP ``clearance_mm`` above the board's top over plan ``frame``.

    The tool keeps the frame's heading and tool angle; the solution is seeded at ``q_seed_rad``
    (the frame's own joint angles) to keep the cut's arm configuration. Returns the joint angles
    and the messages of any failed check (empty where it solved cleanly).
    """
    frames = BoardFrames(frame["x_mm"], frame["y_mm"], frame["heading_deg"], frame["tool_angle_deg"], -clearance_mm)
    report = check_frames(frames, robot, tool, workobject, q_seed_rad=q_seed_rad)
    return report.q_rad[0], tuple(report.messages())
