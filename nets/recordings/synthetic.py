"""Synthetic recordings: a craftsman's strokes written as a lab would record them, with the truth.

For tests, fixtures and docs, :func:`write_synthetic_recording` plays a recording session
on the virtual workshop and writes what its instruments would have written:

- the take, in Motive's CSV layout: the tool's and the board's rigid bodies at 120 Hz,
  fitted to markers tracked with 0.2 mm noise (:mod:`~nets.recordings.synthetic_markers`),
  with dropped frames in short bursts, one long gap while the tool is in the air, the
  bodies' own marker columns and two unlabelled reflections;
- a pivot recording of the tool, swung about its held edge;
- the force log at 1 kHz, with the force sensor's noise, on a clock of its own;
- the carved board, 'scanned' as a noisy mesh in a frame of its own, and its fiducials.

It also returns the truth: what the carver did at every moment (tip, tool angle, feed,
force) and what the wood did (the workshop's groove depth, width and carved length), so a
test can compare an import with it. Everything here is simulated.
"""

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from nets.errors import NetsError
from nets.recordings.board_frame import BoardFrame
from nets.recordings.cut_detection import CutDetection
from nets.recordings.fiducials import write_fiducials
from nets.recordings.force_log import write_force_log
from nets.recordings.importer import RecordingSetup
from nets.recordings.motive import write_motive_csv
from nets.recordings.synthetic_carving import carve_strokes, carved_length_mm, groove_profile, removal_heightfield
from nets.recordings.synthetic_markers import (BOARD_MARKERS_MM, TOOL_MARKERS_MM, lost_frames, stray_marker,
                                               track_body)
from nets.recordings.synthetic_strokes import Stroke, ToolMotion, draw_strokes, stroke_motion, stroke_tremors
from nets.workshop.commands import FrameCommands
from nets.workshop.measurement import ForceSensor, MotionCapture
from nets.workshop.physics import FrameOutcomes
from nets.workshop.sessions import SkilledCarver
from nets.workshop.workshop import Workshop

#: The board frame on the board's rigid body in a synthetic take: the body was defined in
#: Motive's y-up volume with the board lying flat, so board up is body y and across is -z.
BOARD_AXES = "x,-z,y"
#: The true tip of the gouge in its rigid body's frame (mm): 185 mm below the marker tree.
TRUE_TIP_MM = (1.5, -2.0, -185.0)
_BOARD_CORNER_IN_VOLUME_MM = np.array([-200.0, 760.0, 350.0])
_MARKERS_ABOVE_SURFACE_MM = 15.0
_PIVOT_IN_VOLUME_MM = np.array([400.0, 760.0, 250.0])
_SENSOR_DIRECTION = np.array([0.2, -0.1, 1.0]) / np.linalg.norm([0.2, -0.1, 1.0])
_SENSOR_LEVER_MM = np.array([0.0, 0.0, -150.0])


@dataclass(frozen=True)
class SyntheticSession:
    """What a synthetic recording session holds, and how it is recorded.

    Parameters
    ----------
    n_strokes : int
    board_length_mm, board_width_mm : float
    grain_direction_deg : float
        The heading that cuts with the grain (deg from the board's x axis).
    carver : SkilledCarver
        How the strokes are chosen and made (the human session's carver by default).
    mocap_rate_hz, force_rate_hz : float
    clock_offset_s : float
        ``t_mocap - t_force`` of the two instruments' clocks (s).
    motion_capture : MotionCapture
        Its ``position_sd_mm`` is each marker's noise.
    force_sensor : ForceSensor
        Noise of each force component (N): ``hypot(sd_n, relative_sd * force)``.
    lost_bursts_per_s : float
        Bursts of 1 to 8 dropped frames per second, for each body.
    scan_pixel_mm, scan_noise_sd_mm : float
        The scan mesh's grid and its vertices' noise (mm).
    scan_side_depth_mm : float
        How far down the board's sides the scan reaches (mm; 0: the top alone, which only
        fiducials can register).
    pivot_duration_s : float
    length_units : str
        Motive's Length Units for the take and the pivot recording.
    marker_columns : bool
        Write the rigid bodies' marker columns too (Motive does by default).
    torque_columns : bool
        Write the sensor's torques too (the import reads past them).
    tool_body, board_body : str
        The rigid bodies' names.
    stalled_strokes : tuple of int
        Strokes the carver drives in ``stall_depth_mm`` deep, where the workshop's edge
        catches: the tool stops, pushed, for half a second and is pulled out.
    stall_depth_mm : float
    """

    n_strokes: int = 3
    board_length_mm: float = 300.0
    board_width_mm: float = 200.0
    grain_direction_deg: float = 0.0
    carver: SkilledCarver = SkilledCarver()
    mocap_rate_hz: float = 120.0
    force_rate_hz: float = 1000.0
    clock_offset_s: float = 0.437
    motion_capture: MotionCapture = MotionCapture()
    force_sensor: ForceSensor = ForceSensor()
    lost_bursts_per_s: float = 1.0
    scan_pixel_mm: float = 0.5
    scan_noise_sd_mm: float = 0.1
    scan_side_depth_mm: float = 10.0
    pivot_duration_s: float = 6.0
    length_units: str = "Millimeters"
    marker_columns: bool = True
    torque_columns: bool = True
    tool_body: str = "Gouge"
    board_body: str = "Board"
    stalled_strokes: tuple = ()
    stall_depth_mm: float = 6.0

    @property
    def board_frame(self) -> BoardFrame:
        """The board frame on the board's body: the markers' centroid sits over the board's middle."""
        centroid = np.array([0.5 * self.board_length_mm, 0.5 * self.board_width_mm, _MARKERS_ABOVE_SURFACE_MM])
        return BoardFrame(BOARD_AXES, tuple(-(BoardFrame(BOARD_AXES).rotation @ centroid)))

    def setup(self, workshop: Workshop) -> RecordingSetup:
        """How to import a recording of this session."""
        return RecordingSetup(tool_body=self.tool_body, board_body=self.board_body, board_frame=self.board_frame,
                              board_length_mm=self.board_length_mm, board_width_mm=self.board_width_mm,
                              grain_direction_deg=self.grain_direction_deg, gouge=workshop.gouge)


@dataclass(frozen=True, eq=False)
class SyntheticTruth:
    """What really happened in a synthetic recording (simulated).

    Attributes
    ----------
    strokes : list of Stroke
    motion : ToolMotion
        The tool's true motion on a 1 ms grid of the motion-capture clock.
    force_n, feed_mm_s : ndarray, shape (m,)
        True resultant force (N) and in-plane tip speed (mm/s) on the same grid.
    commands : FrameCommands
        The strokes as dense frames (1 mm apart) sent to the workshop.
    outcomes : FrameOutcomes
        The workshop's answer at each of them.
    tracked_length_mm, carved_length_mm : ndarray, shape (n_strokes,)
        How far the edge ran deeper than the cut-detection threshold, and how long the
        groove deeper than a scan resolves is (mm).
    clock_offset_s : float
    tip_mm : ndarray, shape (3,)
        The true tip in the tool body's frame (mm).
    """

    strokes: list
    motion: ToolMotion
    force_n: np.ndarray
    feed_mm_s: np.ndarray
    commands: FrameCommands
    outcomes: FrameOutcomes
    tracked_length_mm: np.ndarray
    carved_length_mm: np.ndarray
    clock_offset_s: float
    tip_mm: np.ndarray

    def at(self, time_s: np.ndarray) -> dict[str, np.ndarray]:
        """The carver's true commands at the given motion-capture times.

        Returns
        -------
        dict of str to ndarray
            ``tool_angle_deg, feed_mm_s, force_n, tip_depth_mm, s_mm, stroke`` (-1 off a
            stroke), each of the shape of ``time_s``.
        """
        motion = self.motion.at(time_s)
        nearest = np.clip(np.rint(np.asarray(time_s) / (self.motion.time_s[1] - self.motion.time_s[0])).astype(int),
                          0, self.motion.time_s.size - 1)
        return {"tool_angle_deg": motion["tool_angle_deg"],
                "feed_mm_s": np.interp(time_s, self.motion.time_s, self.feed_mm_s),
                "force_n": np.interp(time_s, self.motion.time_s, self.force_n), "tip_depth_mm": -motion["tip_mm"][:, 2],
                "s_mm": motion["s_mm"], "stroke": self.motion.stroke[nearest]}

    def groove_at(self, stroke: int, x_mm: np.ndarray, y_mm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The groove's true depth and width (mm) where points of the board project onto a stroke."""
        line = self.strokes[stroke]
        along = ((np.asarray(x_mm) - line.start_x_mm) * line.direction[0]
                 + (np.asarray(y_mm) - line.start_y_mm) * line.direction[1])
        rows = self.commands.cut == stroke
        s, depth, width = groove_profile(line, self.commands.s_mm[rows], self.outcomes.depth_mm[rows],
                                         self.outcomes.width_mm[rows])
        return np.interp(along, s, depth, left=0.0, right=0.0), np.interp(along, s, width, left=0.0, right=0.0)


@dataclass(frozen=True, eq=False)
class SyntheticRecording:
    """The files of a synthetic recording, how to import them, and the truth."""

    paths: dict
    setup: RecordingSetup
    truth: SyntheticTruth


def write_synthetic_recording(folder, session: SyntheticSession = SyntheticSession(), seed: int = 0,
                              workshop: Workshop | None = None, scan: bool = True) -> SyntheticRecording:
    """Play a recording session on the virtual workshop and write its files into ``folder``.

    Parameters
    ----------
    folder : str or os.PathLike
        An existing directory; gets ``take.csv``, ``pivot.csv``, ``force.csv`` and, with
        ``scan``, ``scan.ply`` and ``fiducials.csv``.
    session : SyntheticSession
    seed : int
        Fixes the strokes, the wood and every instrument's noise.
    workshop : Workshop, optional
        The wood and the tool; default ``Workshop(seed=seed)``.
    scan : bool
        Carve the board into a scan mesh as well.

    Returns
    -------
    SyntheticRecording

    Examples
    --------
    >>> import tempfile
    >>> recording = write_synthetic_recording(tempfile.mkdtemp(), SyntheticSession(n_strokes=2), seed=1, scan=False)
    >>> sorted(recording.paths), len(recording.truth.strokes)
    (['force', 'mocap', 'pivot'], 2)
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise NetsError(f"cannot write a synthetic recording into {folder}: it is not a directory")
    workshop = workshop or Workshop(seed=seed)
    rng = np.random.default_rng([seed, 0x5EC0])
    strokes = draw_strokes(session.n_strokes, session.board_length_mm, session.board_width_mm,
                           session.grain_direction_deg, rng, session.carver, workshop.gouge)
    strokes = [dataclasses.replace(stroke, depth_mm=session.stall_depth_mm) if k in session.stalled_strokes else stroke
               for k, stroke in enumerate(strokes)]
    tremors = stroke_tremors(strokes, rng, session.carver.tremor_deg, session.carver.tremor_correlation_mm)
    commands, outcomes = carve_strokes(strokes, tremors, workshop, session.grain_direction_deg)
    motion = stroke_motion(strokes, tremors,
                           [_edge_profile(stroke, commands, outcomes, k) for k, stroke in enumerate(strokes)],
                           [_stall_s(commands, outcomes, k) for k in range(len(strokes))])
    truth = _truth(strokes, motion, commands, outcomes, session)
    paths = {"mocap": folder / "take.csv", "pivot": folder / "pivot.csv", "force": folder / "force.csv"}
    _write_take(paths["mocap"], motion, session, rng)
    _write_pivot(paths["pivot"], session, rng)
    _write_force(paths["force"], motion, truth.force_n, session, rng)
    if scan:
        from nets.recordings.scan import write_synthetic_scan  # trimesh loads only when a scan is made

        removal = removal_heightfield(strokes, commands.cut, commands.s_mm, outcomes.depth_mm, outcomes.width_mm,
                                      session.board_length_mm, session.board_width_mm, session.scan_pixel_mm)
        paths["scan"], paths["fiducials"] = folder / "scan.ply", folder / "fiducials.csv"
        fiducials = _fiducials(session)
        found = write_synthetic_scan(removal, paths["scan"], rng=rng, noise_sd_mm=session.scan_noise_sd_mm,
                                     board_to_scan=_scan_pose(rng), fiducials_board_mm=fiducials,
                                     side_depth_mm=session.scan_side_depth_mm)
        write_fiducials(paths["fiducials"], fiducials, found)
    return SyntheticRecording(paths, session.setup(workshop), truth)


def _truth(strokes, motion: ToolMotion, commands: FrameCommands, outcomes: FrameOutcomes,
           session: SyntheticSession) -> SyntheticTruth:
    threshold = CutDetection().depth_threshold_mm
    feed = np.hypot(*np.gradient(motion.tip_mm[:, :2], motion.time_s, axis=0).T)
    return SyntheticTruth(
        strokes, motion, _force_along_motion(motion, strokes, commands, outcomes), feed, commands, outcomes,
        np.array([_tracked_length(motion, k, threshold) for k in range(len(strokes))]),
        np.array([carved_length_mm(stroke, commands.s_mm[commands.cut == k], outcomes.depth_mm[commands.cut == k])
                  for k, stroke in enumerate(strokes)]),
        session.clock_offset_s, np.array(TRUE_TIP_MM))


def _write_take(path, motion: ToolMotion, session: SyntheticSession, rng):
    time = np.arange(0.0, motion.time_s[-1], 1.0 / session.mocap_rate_hz)
    truth = motion.at(time)
    board_rotation = Rotation.from_matrix(session.board_frame.rotation)  # board frame to volume (body axes = volume's)
    tool_in_board = _tool_rotation(truth["heading_deg"], truth["tool_angle_deg"])
    tool_rotation = board_rotation * tool_in_board
    tool_position = (_BOARD_CORNER_IN_VOLUME_MM + board_rotation.apply(truth["tip_mm"])
                     - tool_rotation.apply(np.asarray(TRUE_TIP_MM)))
    board_position = np.tile(_BOARD_CORNER_IN_VOLUME_MM - board_rotation.apply(
        session.board_frame.rotation.T @ np.asarray(session.board_frame.origin_mm)), (time.size, 1))
    sd = session.motion_capture.position_sd_mm
    lost_tool = lost_frames(time.size, rng, session.lost_bursts_per_s, session.mocap_rate_hz)
    lost_tool |= _long_gap(time, motion)
    tool = track_body(tool_rotation, tool_position, TOOL_MARKERS_MM, sd, lost_tool, rng)
    board = track_body(Rotation.identity(time.size), board_position, BOARD_MARKERS_MM, sd,
                       lost_frames(time.size, rng, session.lost_bursts_per_s, session.mocap_rate_hz), rng)
    markers = {}
    if session.marker_columns:
        for name, body in ((session.tool_body, tool), (session.board_body, board)):
            for k in range(body.markers_mm.shape[1]):
                markers[f"{name}:Marker{k + 1}"] = ("Rigid Body Marker", body.markers_mm[:, k])
    middle = _BOARD_CORNER_IN_VOLUME_MM + board_rotation.apply([0.5 * session.board_length_mm, 0.0, 300.0])
    for k in range(2):
        markers[f"Unlabeled {1000 + k}"] = ("Marker", stray_marker(time.size, rng, middle + 40.0 * k))
    write_motive_csv(path, time, session.mocap_rate_hz,
                     {session.tool_body: (tool.position_mm, tool.quaternion_xyzw),
                      session.board_body: (board.position_mm, board.quaternion_xyzw)},
                     markers, length_units=session.length_units)


def _tool_rotation(heading_deg: np.ndarray, tool_angle_deg: np.ndarray) -> Rotation:
    """The tool body's rotation into the board frame: its tip-to-origin axis along the shaft, no roll."""
    h, a = np.deg2rad(heading_deg), np.deg2rad(tool_angle_deg)
    heading = np.column_stack([np.cos(h), np.sin(h), np.zeros_like(h)])
    shaft = -np.cos(a)[:, None] * heading + np.sin(a)[:, None] * np.array([0.0, 0.0, 1.0])
    lateral = np.cross([0.0, 0.0, 1.0], heading)
    in_board = np.stack([shaft, lateral, np.cross(shaft, lateral)], axis=2)
    body_shaft = -np.asarray(TRUE_TIP_MM) / np.linalg.norm(TRUE_TIP_MM)
    body_lateral = np.cross(body_shaft, [1.0, 0.0, 0.0])
    body_lateral /= np.linalg.norm(body_lateral)
    in_body = np.column_stack([body_shaft, body_lateral, np.cross(body_shaft, body_lateral)])
    return Rotation.from_matrix(in_board @ in_body.T)


def _long_gap(time: np.ndarray, motion: ToolMotion) -> np.ndarray:
    """A 0.4 s loss of the tool in the middle of its first travel in the air (longer than is bridged)."""
    stroke = np.interp(time, motion.time_s, motion.stroke.astype(float))
    travel = np.flatnonzero(np.diff(np.r_[0, (stroke == -1).astype(int)]) == 1)
    gap = np.zeros(time.size, dtype=bool)
    inner = [start for start in travel if start > 0]
    if inner:
        run_end = inner[0] + int(np.argmax(stroke[inner[0]:] != -1))
        middle = (inner[0] + run_end) // 2
        gap[max(middle - 24, inner[0]):middle + 24] = True
    return gap


def _write_pivot(path, session: SyntheticSession, rng):
    """The tool swung about its held edge: a wobbling cone about the vertical, and a roll."""
    time = np.arange(0.0, session.pivot_duration_s, 1.0 / session.mocap_rate_hz)
    body_shaft = -np.asarray(TRUE_TIP_MM) / np.linalg.norm(TRUE_TIP_MM)
    upright, _ = Rotation.align_vectors([[0.0, 1.0, 0.0]], [body_shaft])
    tilt = np.deg2rad(20.0 + 8.0 * np.sin(2.0 * np.pi * 0.3 * time))
    azimuth = 2.0 * np.pi * 0.25 * time
    roll = np.deg2rad(30.0) * np.sin(2.0 * np.pi * 0.2 * time)
    rotation = (Rotation.from_rotvec(tilt[:, None] * np.column_stack([np.cos(azimuth), 0.0 * time, np.sin(azimuth)]))
                * Rotation.from_rotvec(roll[:, None] * np.array([0.0, 1.0, 0.0])) * upright)
    position = _PIVOT_IN_VOLUME_MM - rotation.apply(np.asarray(TRUE_TIP_MM))
    lost = lost_frames(time.size, rng, session.lost_bursts_per_s, session.mocap_rate_hz)
    tool = track_body(rotation, position, TOOL_MARKERS_MM, session.motion_capture.position_sd_mm, lost, rng)
    write_motive_csv(path, time, session.mocap_rate_hz, {session.tool_body: (tool.position_mm, tool.quaternion_xyzw)},
                     length_units=session.length_units, take_name="pivot")


def _write_force(path, motion: ToolMotion, force_n: np.ndarray, session: SyntheticSession, rng):
    """The force log on the sensor's own clock, half a second longer than the take at either end."""
    time = np.arange(-0.5, motion.time_s[-1] + 0.5, 1.0 / session.force_rate_hz) - session.clock_offset_s
    force = np.interp(time + session.clock_offset_s, motion.time_s, force_n, left=0.0, right=0.0)
    sensor = session.force_sensor
    sd = np.hypot(sensor.sd_n, sensor.relative_sd * force)
    vector = force[:, None] * _SENSOR_DIRECTION + rng.normal(0.0, 1.0, (time.size, 3)) * sd[:, None]
    torque = np.cross(_SENSOR_LEVER_MM, vector) / 1000.0 if session.torque_columns else None
    write_force_log(path, time, vector, torque)


def _force_along_motion(motion: ToolMotion, strokes: list[Stroke], commands: FrameCommands,
                        outcomes: FrameOutcomes) -> np.ndarray:
    """The true force at every moment: the workshop's at its frames, zero where the edge is out.

    An edge pulled out of a stall still bears on the wood while it rises: its force falls in
    proportion to its depth.
    """
    force = np.zeros(motion.time_s.size)
    depth = -motion.tip_mm[:, 2]
    for k, stroke in enumerate(strokes):
        rows = commands.cut == k
        on = (motion.stroke == k) & motion.cutting
        force[on] = np.interp(motion.s_mm[on], np.r_[0.0, commands.s_mm[rows], stroke.length_mm],
                              np.r_[0.0, outcomes.force_n[rows], 0.0])
        last = np.flatnonzero(on)[-1]
        leaving = np.flatnonzero((motion.stroke == k) & ~on)
        leaving = leaving[leaving > last]
        if depth[last] > 0:
            force[leaving] = force[last] * np.clip(depth[leaving] / depth[last], 0.0, 1.0)
    return force


def _edge_profile(stroke: Stroke, commands: FrameCommands, outcomes: FrameOutcomes, k: int):
    """Where the workshop's edge went along a stroke: (s_mm, depth_mm), from the surface at s = 0.

    The groove is the edge's path deepened by tear-out; the edge is the groove less it.
    """
    rows = commands.cut == k
    edge = np.maximum(outcomes.depth_mm[rows] - outcomes.tearout_depth_mm[rows], 0.0)
    return np.r_[0.0, commands.s_mm[rows], stroke.length_mm], np.r_[0.0, edge, edge[-1]]


def _stall_s(commands: FrameCommands, outcomes: FrameOutcomes, stroke: int) -> float | None:
    """Where a stroke's edge caught (the arc length of its first tool-damaging frame), or None."""
    rows = np.flatnonzero((commands.cut == stroke) & outcomes.tool_damaging)
    return float(commands.s_mm[rows[0]]) if rows.size else None


def _tracked_length(motion: ToolMotion, stroke: int, threshold_mm: float) -> float:
    deep = (motion.stroke == stroke) & (-motion.tip_mm[:, 2] > threshold_mm)
    return float(motion.s_mm[deep].max() - motion.s_mm[deep].min()) if deep.any() else 0.0


def _fiducials(session: SyntheticSession) -> np.ndarray:
    """Eight targets on the board's top, 5 mm in from its edges: at the corners and mid-sides."""
    inset = 5.0
    x = [inset, 0.5 * session.board_length_mm, session.board_length_mm - inset]
    y = [inset, 0.5 * session.board_width_mm, session.board_width_mm - inset]
    return np.array([[a, b, 0.0] for a in x for b in y if not (a == x[1] and b == y[1])])


def _scan_pose(rng) -> np.ndarray:
    """Where photogrammetry puts the board: turned and moved arbitrarily (mm)."""
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_rotvec(rng.normal(0.0, 0.6, 3)).as_matrix()
    pose[:3, 3] = rng.uniform(-500.0, 500.0, 3)
    return pose

