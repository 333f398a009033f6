"""Time-parameterisation of a plan: each cut with toppra at its planned feed, the moves between with ruckig.

A cut's joint path is a cubic spline through its frames' joint angles, over s, the TCP's chord
length along the frames (mm). toppra finds the fastest rest-to-rest time law s(t) within the joint
speed and acceleration limits and the planned feed (``TcpSpeedConstraint``), so a cut runs at its
feed wherever the joints allow it. toppra holds its constraints at gridpoints only (ten per frame
interval, more at the ends): the result is re-checked at ten times as many samples against every
limit, and retimed with all limits lowered in 5 % steps until the re-check holds; the margin used
is recorded.
"""

from dataclasses import dataclass, field, replace

import numpy as np
from toppra import SplineInterpolator
from toppra.algorithm import TOPPRA
from toppra.constraint import DiscretizationType, JointAccelerationConstraint, JointVelocityConstraint

from planner.errors import PlannerError
from planner.motion.limits import JERK_RISE_S, LimitCheck, MotionLimits, check_motion, tcp_points_mm
from planner.motion.tcp_speed import TcpSpeedConstraint, tcp_speed_per_path_rate
from planner.motion.time_law import CutTrajectory
from planner.motion.transfer import TransferSettings
from robot_model.irb1600 import Robot
from robot_model.kinematics import check_frames
from robot_model.tool import GougeTool
from robot_model.workobject import BoardFrames, WorkObject

FEED_SHORTFALL_REL = 0.01
"""A frame slower than its planned feed by more than this fraction counts as held back by the joints."""


@dataclass(frozen=True)
class TimingSettings:
    """How plans are timed.

    Attributes
    ----------
    limit_fraction : float
        Safety fraction (0, 1] applied to the robot's joint speed, acceleration and jerk limits.
    grid_per_frame : int
        toppra gridpoints per frame interval.
    oversample : int
        Re-check samples per toppra gridpoint.
    margin_step, max_margin : float
        How far the limits are lowered per retiming after a failed re-check, and at most.
    clearance_mm : float
        Height of the TCP over the board's top where each cut is entered and left (mm); more than
        ``transfer.margin_mm``.
    jerk_rise_s : float
        Assumed time to build up full joint acceleration (s), which sets the jerk limits of air moves.
    transfer : TransferSettings
        How cuts are joined through the air, as ``carve rapid`` joins them.
    """

    limit_fraction: float = 1.0
    grid_per_frame: int = 10
    oversample: int = 10
    margin_step: float = 0.05
    max_margin: float = 0.5
    clearance_mm: float = 20.0
    jerk_rise_s: float = JERK_RISE_S
    transfer: TransferSettings = TransferSettings()

    def __post_init__(self):
        for name in ("grid_per_frame", "oversample"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise PlannerError(f"timing {name} is {getattr(self, name)!r}; it must be an integer >= 1")
        self.transfer.check_clearance(self.clearance_mm, "timing")
        if not (0.0 < self.margin_step <= self.max_margin < 1.0):
            raise PlannerError(f"timing margin_step {self.margin_step!r} and max_margin {self.max_margin!r} "
                               "must satisfy 0 < margin_step <= max_margin < 1")


@dataclass(frozen=True)
class CutTiming:
    """One cut, timed, or the reason it was not.

    Per-frame arrays have K rows, one per frame; where the cut was not timed they are NaN, but for
    ``q_rad``, which holds what inverse kinematics found.

    Attributes
    ----------
    cut_id : str
    status : str
        ``timed``; ``over_limit`` (timed, but a limit still failed its re-check at ``max_margin``);
        ``frames_failed`` (a frame out of reach, near a joint limit or a singularity, a wrist flip,
        or two frames at one point: not timed);
        ``toppra_failed`` (no time law within the limits: not timed).
    t_s : ndarray, shape (K,)
        Time at each frame from the cut's start (s).
    q_rad, qd_rad_s, qdd_rad_s2 : ndarray, shape (K, 6)
        Joint angles (rad), speeds (rad/s) and accelerations (rad/s^2) at the frames.
    tcp_speed_mm_s, feed_mm_s : ndarray, shape (K,)
        Achieved TCP speed and planned feed at the frames (mm/s).
    duration_s, planned_feed_time_s : float
        The cut's time, and its time at exactly the planned feed throughout (s).
    margin_used : float
        Fraction by which every limit was lowered to pass the re-check.
    feed_shortfall_frames : tuple of int
        Frames (not the first or last, which start and end at rest) slower than their feed.
    check : LimitCheck or None
        The dense re-check of the final timing.
    messages : tuple of str
        Why it was not timed, what failed its re-check, where the joints held the feed back.
    trajectory : CutTrajectory or None
    """

    cut_id: str
    status: str
    t_s: np.ndarray
    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    qdd_rad_s2: np.ndarray
    tcp_speed_mm_s: np.ndarray
    feed_mm_s: np.ndarray
    duration_s: float
    planned_feed_time_s: float
    margin_used: float = float("nan")
    feed_shortfall_frames: tuple = ()
    check: LimitCheck | None = None
    messages: tuple = ()
    trajectory: CutTrajectory | None = field(default=None, repr=False, compare=False)

    @property
    def checked(self) -> bool:
        """Whether the dense re-check found every limit kept."""
        return self.check is not None and self.check.is_success()

    @property
    def feed_shortfall_fraction(self) -> float:
        return len(self.feed_shortfall_frames) / len(self.feed_mm_s)

    def is_success(self) -> bool:
        return self.status == "timed" and self.checked

    def to_dict(self) -> dict:
        """The cut's report as JSON-ready values; what an untimed cut lacks is None."""
        return {"id": self.cut_id, "status": self.status, "frames": len(self.feed_mm_s),
                "cutting_s": _json_number(self.duration_s),
                "planned_feed_time_s": _json_number(self.planned_feed_time_s),
                "margin_used": _json_number(self.margin_used),
                "feed_shortfall_fraction": self.feed_shortfall_fraction,
                "checked": self.checked, "messages": list(self.messages)}


def _json_number(value):
    return float(value) if np.isfinite(value) else None


def time_cut(robot: Robot, tool: GougeTool, workobject: WorkObject, cut_frames, q_seed=None,
             settings: TimingSettings = TimingSettings(), cut_id: str = "cut") -> CutTiming:
    """Time one cut at its planned feed, rest to rest, within the robot's limits.

    Parameters
    ----------
    robot, tool, workobject : Robot, GougeTool, WorkObject
    cut_frames : sequence of dict
        The cut's frames (contract 2): ``x_mm``, ``y_mm``, ``heading_deg``, ``tool_angle_deg``,
        ``depth_mm``, ``feed_mm_s`` and, where the cut meets a carved surface, ``surface_mm``.
    q_seed : array_like, shape (6,), optional
        Seeds inverse kinematics at the first frame (rad), e.g. the last cut's last joint angles.
    settings : TimingSettings
    cut_id : str
        Named in the messages.

    Examples
    --------
    >>> frames = [{"x_mm": x, "y_mm": 100.0, "heading_deg": 0.0, "tool_angle_deg": 30.0, "depth_mm": 2.0,
    ...            "feed_mm_s": 20.0} for x in np.linspace(100.0, 200.0, 41)]
    >>> timing = time_cut(Robot.load("irb1600-10-1.45"), GougeTool(), WorkObject(), frames)
    >>> timing.status, round(timing.duration_s, 2), timing.checked
    ('timed', 5.0, True)
    """
    if not cut_frames:
        raise PlannerError(f"cut {cut_id!r} has no frames; timing needs at least 1")
    cut_frames = _with_ends_if_single(cut_frames)
    feed = np.array([f["feed_mm_s"] for f in cut_frames], dtype=float)
    edge = [dict(f, depth_mm=f.get("surface_mm", 0.0) + f["depth_mm"]) for f in cut_frames]
    report = check_frames(BoardFrames.from_plan(edge), robot, tool, workobject, q_seed_rad=q_seed)
    untimed = dict(t_s=np.full(len(feed), np.nan), qd_rad_s=np.full((len(feed), 6), np.nan),
                   qdd_rad_s2=np.full((len(feed), 6), np.nan), tcp_speed_mm_s=np.full(len(feed), np.nan),
                   feed_mm_s=feed, duration_s=float("nan"), planned_feed_time_s=float("nan"))
    if not report.is_success():
        return CutTiming(cut_id, "frames_failed", q_rad=report.q_rad, messages=tuple(report.messages()), **untimed)
    points = np.array([[f["x_mm"], f["y_mm"], -f["depth_mm"]] for f in edge])
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if chords.min() < 1e-6:
        frame = int(np.argmin(chords)) + 1
        return CutTiming(cut_id, "frames_failed", q_rad=report.q_rad, messages=(
            f"frame {frame} is {chords.min():.2g} mm from frame {frame - 1}; a cut's frames must advance",),
            **untimed)
    s_knots = np.r_[0.0, np.cumsum(chords)]
    path = SplineInterpolator(s_knots, report.q_rad)
    grid = _gridpoints(s_knots, settings.grid_per_frame)
    limits = MotionLimits.of(robot, settings.limit_fraction, settings.jerk_rise_s)
    for step in range(round(settings.max_margin / settings.margin_step) + 1):
        margin = step * settings.margin_step
        scaled = limits.scaled(1.0 - margin)
        constraints = [JointVelocityConstraint(scaled.velocity_rad_s),
                       JointAccelerationConstraint(scaled.acceleration_rad_s2,
                                                   discretization_scheme=DiscretizationType.Interpolation),
                       TcpSpeedConstraint(robot, tool, s_knots, feed * (1.0 - margin))]
        sd = TOPPRA(constraints, path, gridpoints=grid).compute_parameterization(0.0, 0.0)[1]
        if sd is None:
            return CutTiming(cut_id, "toppra_failed", q_rad=report.q_rad, margin_used=margin, messages=(
                "toppra found no time law within the joint limits and the feed",), **untimed)
        trajectory = CutTrajectory(path, grid, np.maximum(sd, 0.0))
        check = _recheck(trajectory, limits, (s_knots, feed),
                         robot, tool, workobject, settings.oversample)
        if check.is_success():
            break
    return _report(cut_id, trajectory, check, margin, feed, s_knots, grid, robot, tool)


def _with_ends_if_single(cut_frames):
    """A one-frame cut as the segment it stands for: its frame sits mid-way along ``2 s_mm``
    of travel (half a frame spacing, 2.5 mm by default, either side), at the frame's commands."""
    if len(cut_frames) > 1:
        return list(cut_frames)
    frame = cut_frames[0]
    half = float(frame.get("s_mm") or 2.5)
    c, s = np.cos(np.deg2rad(frame["heading_deg"])), np.sin(np.deg2rad(frame["heading_deg"]))
    return [dict(frame, x_mm=frame["x_mm"] + k * half * c, y_mm=frame["y_mm"] + k * half * s) for k in (-1.0, 1.0)]


def _gridpoints(s_knots, per_frame: int) -> np.ndarray:
    """``per_frame`` gridpoints per frame interval, the first and last grid intervals halved 8 times.

    toppra's time law is linear in (ds/dt)^2 between gridpoints, so from rest it takes a whole grid
    interval to reach the feed, which the arm does within a few hundredths of a mm: the halving
    towards the ends keeps that artefact of the grid to 1/256 of a grid interval.
    """
    uniform = np.interp(np.arange((len(s_knots) - 1) * per_frame + 1) / per_frame, np.arange(len(s_knots)), s_knots)
    halves = 0.5 ** np.arange(1, 9)
    ends = np.r_[uniform[0] + (uniform[1] - uniform[0]) * halves, uniform[-1] - (uniform[-1] - uniform[-2]) * halves]
    return np.sort(np.r_[uniform, ends])


def _recheck(trajectory, limits, feed_knots, robot, tool, workobject, oversample) -> LimitCheck:
    t = np.linspace(0.0, trajectory.duration_s, len(trajectory.gridpoints_mm) * oversample)
    s = trajectory.path_position(t)
    q = trajectory.path(s)
    # toppra bounds no jerk: the controller's path interpolation smooths the acceleration steps.
    return check_motion(t, q, replace(limits, jerk_rad_s3=None), tcp_mm=tcp_points_mm(robot, tool, workobject, q),
                        max_tcp_speed_mm_s=np.interp(s, *feed_knots))


def _report(cut_id, trajectory, check, margin, feed, s_knots, grid, robot, tool) -> CutTiming:
    at = np.searchsorted(grid, s_knots)
    sd, sdd = trajectory.sd[at], np.r_[trajectory.sdd, trajectory.sdd[-1]][at]
    q, dq, ddq = trajectory.path(s_knots), trajectory.path(s_knots, 1), trajectory.path(s_knots, 2)
    speed = tcp_speed_per_path_rate(robot, tool, q, dq) * sd
    per_rate = tcp_speed_per_path_rate(robot, tool, trajectory.path(grid), trajectory.path(grid, 1))
    pace = per_rate / np.interp(grid, s_knots, feed)   # s per mm of s at exactly the feed
    planned = float(np.sum((pace[1:] + pace[:-1]) / 2.0 * np.diff(grid)))
    inner = np.arange(1, len(feed) - 1)
    short = tuple(int(k) for k in inner[speed[inner] < feed[inner] * (1.0 - FEED_SHORTFALL_REL)])
    messages = [f"re-check: {message}" for message in check.violations]
    if short:
        k = min(short, key=lambda i: speed[i] / feed[i])
        held = "the joint limits" + (f" and a {margin:.0%} retiming margin" if margin else "")
        messages.append(f"{held} hold the TCP below its planned feed at {len(short)} of {len(feed)} frames "
                        f"(slowest: frame {k}, {speed[k]:.1f} of {feed[k]:.1f} mm/s)")
    return CutTiming(cut_id, "timed" if check.is_success() else "over_limit", trajectory.t_grid_s[at], q,
                     dq * sd[:, None], ddq * sd[:, None] ** 2 + dq * sdd[:, None], speed, feed,
                     trajectory.duration_s, planned, margin, short, check, tuple(messages), trajectory)
