"""The limits a timed motion must keep, and the re-check of sampled motions against them.

The re-check is independent of the solvers that made the motion: it takes joint angles at sample
times (and TCP positions, for the speed limit) and differentiates them itself. Each derivative is a
forward difference, the mean rate over one sample interval, so it never exceeds the true peak: a
violation it finds is real, and one it misses lasts less than a sample interval.
"""

from dataclasses import dataclass, replace

import numpy as np

from planner.errors import PlannerError
from robot_model.irb1600 import JOINT_NAMES, Robot
from robot_model.tolerances import TOLERANCES
from robot_model.tool import GougeTool
from robot_model.workobject import WorkObject

JERK_RISE_S = 0.05
"""Assumed time for a joint to build up its full acceleration (s): jerk limit = acceleration / this.
ABB publishes no jerk limits (the controller shapes them itself); 50 ms is this project's assumption."""


@dataclass(frozen=True)
class MotionLimits:
    """Joint limits in the kinematics' units.

    Attributes
    ----------
    position_rad : ndarray, shape (6, 2)
        Lower and upper joint angle per joint (rad).
    velocity_rad_s, acceleration_rad_s2 : ndarray, shape (6,)
        Largest joint speed (rad/s) and acceleration (rad/s^2).
    jerk_rad_s3 : ndarray, shape (6,), or None
        Largest joint jerk (rad/s^3); None where the motion's generator bounds no jerk (toppra).

    Examples
    --------
    >>> limits = MotionLimits.of(Robot.load("irb1600-10-1.45"), fraction=0.5)
    >>> round(float(np.degrees(limits.velocity_rad_s[0])), 1), round(float(np.degrees(limits.jerk_rad_s3[0])))
    (90.0, 3000)
    """

    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    acceleration_rad_s2: np.ndarray
    jerk_rad_s3: np.ndarray | None = None

    @classmethod
    def of(cls, robot: Robot, fraction: float = 1.0, jerk_rise_s: float = JERK_RISE_S) -> "MotionLimits":
        """The robot's limits, speeds and accelerations scaled by the safety ``fraction`` (0, 1]."""
        if not 0.0 < fraction <= 1.0:
            raise PlannerError(f"limit fraction is {fraction!r}; it must be in (0, 1]")
        if not jerk_rise_s > 0.0:
            raise PlannerError(f"jerk_rise_s is {jerk_rise_s!r}; it must be > 0 s")
        acceleration = robot.acceleration_limits_rad_s2 * fraction
        return cls(robot.joint_limits_rad, robot.velocity_limits_rad_s * fraction, acceleration,
                   acceleration / jerk_rise_s)

    def scaled(self, factor: float) -> "MotionLimits":
        """Speeds, accelerations and jerks times ``factor``; the joint ranges are kept."""
        jerk = None if self.jerk_rad_s3 is None else self.jerk_rad_s3 * factor
        return replace(self, velocity_rad_s=self.velocity_rad_s * factor,
                       acceleration_rad_s2=self.acceleration_rad_s2 * factor, jerk_rad_s3=jerk)


@dataclass(frozen=True)
class LimitCheck:
    """The outcome of ``check_motion``.

    Attributes
    ----------
    samples : int
        Samples checked.
    peak : dict
        Largest value over limit per quantity (``position``, ``velocity``, ``acceleration``,
        ``jerk``, ``tcp_speed``), 1.0 at the limit; ``position`` is the distance from the middle
        of the range over half the range.
    violations : tuple of str
        One message per joint and quantity over its limit, at its worst sample.
    """

    samples: int
    peak: dict
    violations: tuple

    def is_success(self) -> bool:
        return not self.violations


def check_motion(t_s, q_rad, limits: MotionLimits, *, tcp_mm=None, max_tcp_speed_mm_s=None,
                 tolerance: float = TOLERANCES.limit_relative) -> LimitCheck:
    """Check a sampled motion against every joint limit and, if given, a TCP speed limit.

    Parameters
    ----------
    t_s : array_like, shape (K,)
        Sample times, strictly increasing (s); uniform spacing keeps each difference an average.
    q_rad : array_like, shape (K, 6)
        Joint angles at the samples (rad).
    limits : MotionLimits
        The jerk is checked only where ``limits.jerk_rad_s3`` is given.
    tcp_mm : array_like, shape (K, 3), optional
        TCP positions at the samples (mm, any fixed frame).
    max_tcp_speed_mm_s : array_like, shape (K,), optional
        Largest TCP speed at each sample (mm/s); the mean of an interval's two ends holds on it.
    tolerance : float
        Relative excess over a speed, acceleration or jerk limit still accepted (ranges are exact).

    Examples
    --------
    >>> limits = MotionLimits.of(Robot.load("irb1600-10-1.45"))
    >>> t = np.linspace(0.0, 0.25, 101)
    >>> q = np.outer(t, [4.0, 0, 0, 0, 0, 0])             # joint 1 at 4 rad/s: over 180 deg/s
    >>> check_motion(t, q, limits).violations[0]
    'joint_1 velocity is 229.2 deg/s at t = 0.001 s; the limit is 180.0 deg/s'
    """
    t, q = np.asarray(t_s, dtype=float), np.asarray(q_rad, dtype=float)
    if t.ndim != 1 or len(t) < 4 or q.shape != (len(t), len(JOINT_NAMES)):
        raise PlannerError(f"a motion to check needs K >= 4 times and joint angles of shape (K, 6); "
                           f"got times {t.shape} and joint angles {q.shape}")
    if not np.all(np.diff(t) > 0.0):
        raise PlannerError(f"sample times must increase; sample {int(np.argmin(np.diff(t))) + 1} does not")
    velocity, tv = _mean_rate(q, t)
    acceleration, ta = _mean_rate(velocity, tv)
    jerk, tj = _mean_rate(acceleration, ta)
    middle = limits.position_rad.mean(axis=1)
    half = (limits.position_rad[:, 1] - limits.position_rad[:, 0]) / 2.0
    rows = [("position", (q - middle) / half, t, 1.0),
            ("velocity", velocity / limits.velocity_rad_s, tv, 1.0 + tolerance),
            ("acceleration", acceleration / limits.acceleration_rad_s2, ta, 1.0 + tolerance)]
    if limits.jerk_rad_s3 is not None:
        rows.append(("jerk", jerk / limits.jerk_rad_s3, tj, 1.0 + tolerance))
    peak, violations = {}, []
    for quantity, signed, times, allowed in rows:
        ratio = np.abs(signed)
        peak[quantity] = float(ratio.max())
        for j in map(int, np.flatnonzero(ratio.max(axis=0) > allowed)):
            k = int(np.argmax(ratio[:, j]))
            violations.append(_message(quantity, j, times[k], signed[k, j], limits))
    if tcp_mm is not None and max_tcp_speed_mm_s is not None:
        speed = np.linalg.norm(np.diff(np.asarray(tcp_mm, dtype=float), axis=0), axis=1) / np.diff(t)
        bound = np.asarray(max_tcp_speed_mm_s, dtype=float)
        ratio = speed / ((bound[1:] + bound[:-1]) / 2.0)
        peak["tcp_speed"] = float(ratio.max())
        k = int(np.argmax(ratio))
        if ratio[k] > 1.0 + tolerance:
            violations.append(f"TCP speed is {speed[k]:.2f} mm/s at t = {tv[k]:.3f} s; "
                              f"the limit there is {speed[k] / ratio[k]:.2f} mm/s")
    return LimitCheck(len(t), peak, tuple(violations))


def _mean_rate(values, t):
    """Forward differences of ``values`` over ``t``, stamped at the interval midpoints."""
    return np.diff(values, axis=0) / np.diff(t)[:, None], (t[1:] + t[:-1]) / 2.0


def _message(quantity, j, time_s, ratio, limits):
    name = JOINT_NAMES[j]
    if quantity == "position":
        lower, upper = np.degrees(limits.position_rad[j])
        return (f"{name} is {(lower + upper) / 2.0 + ratio * (upper - lower) / 2.0:.1f} deg at t = {time_s:.3f} s; "
                f"its range is {lower:.1f} to {upper:.1f} deg")
    limit, unit = {"velocity": (limits.velocity_rad_s, "deg/s"),
                   "acceleration": (limits.acceleration_rad_s2, "deg/s^2"),
                   "jerk": (limits.jerk_rad_s3, "deg/s^3")}[quantity]
    limit_deg = float(np.degrees(limit[j]))
    return (f"{name} {quantity} is {abs(ratio) * limit_deg:.1f} {unit} at t = {time_s:.3f} s; "
            f"the limit is {limit_deg:.1f} {unit}")


def tcp_points_mm(robot: Robot, tool: GougeTool, workobject: WorkObject, q_rad) -> np.ndarray:
    """TCP positions in the board frame, shape (K, 3) in mm, for joint angles ``q_rad``, shape (K, 6)."""
    rotations, positions = robot.flange_poses(q_rad)
    return workobject.to_board_mm(positions + rotations @ tool.flange_to_tcp().translation)
