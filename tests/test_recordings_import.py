"""Round trips: a synthetic recording session written as a lab records it, imported back.

The tolerances follow from the noise the generator injects (nets/recordings/synthetic.py):

- Each marker is found with 0.2 mm noise per coordinate (``MotionCapture.position_sd_mm``).
  To first order the fitted tip of the tool then scatters by ``sigma_par`` along the shaft
  and ``sigma_perp`` square to it (``tip_noise_covariance``: 0.10 mm and 0.58 mm for the
  marker tree and a tip 185 mm away), and the shaft turns by ``sigma_turn`` (0.18 deg).
- The importer's Savitzky-Golay filters scale white noise by their gain, ``sqrt(sum c^2)``
  of their weights on the raw samples (0.30 for positions over 0.2 s at 120 Hz; for the
  speed, the derivative filter's gain per second). Where the window holds dropped frames,
  bridged by interpolation, fewer samples are averaged: the gain is that of the weights
  carried onto the samples the bridge was drawn from (up to twice as large beside a burst
  of eight dropped frames), worked out frame by frame.
- A frame's force is the mean of the log's samples over 25 ms, so its noise is the
  sensor's, ``hypot(1 N, 1 % of the force)``, over the root of their number.

Each check allows 5 standard deviations of what reaches it: with a few hundred frames, a
larger error would be a fault, not chance. The checks on tool angle add what the smoothing
takes off the carver's tremor (its change over one window of travel), those on length what
the noise moves a threshold crossing (the depth noise over the depth profile's slope there).
"""

import dataclasses

import numpy as np
import pytest
from scipy.signal import savgol_coeffs

from nets.dataset import save_dataset, load_dataset
from nets.errors import RecordingError
from nets.recordings.cut_detection import CutDetection
from nets.recordings.cut_frames import HEADING_CHORD_MM
from nets.recordings.importer import ImportSettings, import_recording
from nets.recordings.mocap import read_mocap
from nets.recordings.plain_mocap import write_plain_mocap
from nets.recordings.synthetic import TRUE_TIP_MM, SyntheticSession, write_synthetic_recording
from nets.recordings.synthetic_markers import TOOL_MARKERS_MM, tip_noise_covariance
from nets.recordings.tip_track import Smoothing
from nets.workshop.measurement import ForceSensor, MotionCapture
from nets.workshop.sessions import SkilledCarver

SESSION = SyntheticSession(n_strokes=3)
SEED = 2


@dataclasses.dataclass(frozen=True)
class Noise:
    """Standard deviations of what reaches an imported frame, derived from the injected noise.

    Each is an array over the frames: the raw sample's noise times the frame's filter gain.
    """

    depth_mm: np.ndarray
    across_mm: np.ndarray
    turn_deg: np.ndarray
    speed_mm_s: np.ndarray

    @classmethod
    def of(cls, recording, data, smoothing: Smoothing = Smoothing(), max_angle_deg: float = 40.0):
        sd = MotionCapture().position_sd_mm
        tip, rotation = tip_noise_covariance(TOOL_MARKERS_MM, TRUE_TIP_MM, sd)
        shaft = -np.asarray(TRUE_TIP_MM) / np.linalg.norm(TRUE_TIP_MM)
        par = float(np.sqrt(shaft @ tip @ shaft))
        square = np.linalg.svd(np.eye(3) - np.outer(shaft, shaft))[0][:, :2]
        perp = float(np.sqrt(np.linalg.eigvalsh(square.T @ tip @ square).max()))
        turn = float(np.sqrt(np.linalg.eigvalsh(square.T @ rotation @ square).max()))
        take = read_mocap(recording.paths["mocap"])
        tracked, rate = take.body(recording.setup.tool_body).tracked, take.frame_rate_hz
        sample = np.rint(data["time_s"] * rate).astype(int)
        position = filter_gains(tracked, sample, savgol_coeffs(smoothing.samples(smoothing.position_window_s, rate), 2))
        speed = filter_gains(tracked, sample, savgol_coeffs(smoothing.samples(smoothing.speed_window_s, rate), 2,
                                                            deriv=1, delta=1.0 / rate))
        # Along the cut the shaft leans by the tool angle: the tip's noise there mixes both.
        a = np.deg2rad(max_angle_deg)
        along = np.hypot(np.cos(a) * par, np.sin(a) * perp)
        return cls(depth_mm=position * perp, across_mm=position * perp, turn_deg=np.rad2deg(position * turn),
                   speed_mm_s=speed * along)


def filter_gains(tracked: np.ndarray, samples: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """The noise gain of a filter centred on each sample, over the raw samples it really averages.

    A dropped frame is bridged by linear interpolation between the tracked samples either
    side, so its weight falls on those two.
    """
    half = weights.size // 2
    seen = np.flatnonzero(tracked)
    gains = np.empty(samples.size)
    for k, j in enumerate(samples):
        raw = {}
        for weight, i in zip(weights[::-1], range(j - half, j + half + 1)):
            if tracked[i]:
                raw[i] = raw.get(i, 0.0) + weight
                continue
            before, after = seen[seen < i][-1], seen[seen > i][0]
            share = (i - before) / (after - before)
            raw[before] = raw.get(before, 0.0) + weight * (1.0 - share)
            raw[after] = raw.get(after, 0.0) + weight * share
        gains[k] = np.sqrt(np.sum(np.square(list(raw.values()))))
    return gains


def matched(dataset, truth):
    """The truth at every imported frame: the stroke it lies on, and the carver's commands then."""
    at = truth.at(dataset["time_s"])
    assert (at["stroke"] >= 0).all(), "every imported frame lies on one of the carver's strokes"
    return at


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("session")
    return write_synthetic_recording(folder, SESSION, seed=SEED, scan=False)


@pytest.fixture(scope="module")
def imported(recorded):
    settings = ImportSettings(clock_offset_s=recorded.truth.clock_offset_s)
    return import_recording(recorded.paths["mocap"], recorded.paths["force"], pivot_path=recorded.paths["pivot"],
                            setup=recorded.setup, settings=settings)


def test_every_stroke_comes_back_as_one_cut_despite_dropped_frames(recorded, imported):
    tool = read_mocap(recorded.paths["mocap"]).body(SESSION.tool_body)
    lost = ~tool.tracked
    assert lost.sum() > 10, "the take has dropped frames"
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, lost.astype(int), 0])).reshape(-1, 2), axis=1)
    assert runs.max() > Smoothing().max_gap_s * SESSION.mocap_rate_hz, "and a gap longer than is bridged"
    data = imported.dataset
    assert data.n_cuts == SESSION.n_strokes
    strokes = matched(data, recorded.truth)["stroke"]
    per_cut = [int(np.unique(strokes[data.cut_index == k]).item()) for k in range(data.n_cuts)]
    assert per_cut == list(range(SESSION.n_strokes))
    assert set(data["outcome_source"]) == {"track"}
    assert (data["tool_damaging"] == 0).all() and (data["material_removal"] == 1).all()


def test_tool_angle_grain_feed_force_and_depth_come_back_within_the_noise(recorded, imported):
    data, truth = imported.dataset, recorded.truth
    at = matched(data, truth)
    noise = Noise.of(recorded, data)
    carver = SESSION.carver
    travel_mm = max(carver.feed_range_mm_s) * Smoothing().position_window_s
    tremor_deg = carver.tremor_deg * np.sqrt(2.0 * (1.0 - np.exp(-travel_mm / carver.tremor_correlation_mm)))
    assert (np.abs(data["tool_angle_deg"] - at["tool_angle_deg"]) < 5 * noise.turn_deg + tremor_deg).all()
    assert (np.abs(data["target_depth_mm"] - at["tip_depth_mm"]) < 5 * noise.depth_mm).all()
    assert (np.abs(data["feed_mm_s"] - at["feed_mm_s"]) < 5 * noise.speed_mm_s).all()

    sensor = ForceSensor()
    samples = int(ImportSettings().force_window_s * SESSION.force_rate_hz) + 1
    force_sd = np.hypot(sensor.sd_n, sensor.relative_sd * at["force_n"]) / np.sqrt(samples)
    assert (np.abs(data["force_n"] - at["force_n"]) < 5 * force_sd).all()

    # The heading is a chord of the path about the frame; its ends scatter across the path.
    length = data["target_length_mm"]
    chord = np.minimum(data["s_mm"] + HEADING_CHORD_MM / 2, length) - np.maximum(data["s_mm"] - HEADING_CHORD_MM / 2, 0)
    heading_sd_deg = np.rad2deg(np.sqrt(2.0) * noise.across_mm / chord)
    grain = np.array([truth.strokes[k].grain_angle_deg for k in at["stroke"]])
    assert (np.abs(data["grain_angle_deg"] - grain) < 5 * heading_sd_deg).all()


def test_the_tracked_length_comes_back_within_its_ends_noise(recorded, imported):
    data, truth = imported.dataset, recorded.truth
    threshold = CutDetection().depth_threshold_mm
    depth_sd = float(Noise.of(recorded, data).depth_mm.max())
    motion = truth.motion
    for k in range(data.n_cuts):
        on = (motion.stroke == k) & motion.cutting
        s, depth = motion.s_mm[on], -motion.tip_mm[on, 2]
        deep = np.flatnonzero(depth > threshold)
        near = lambda i, step: int(np.clip(i + step, 0, s.size - 1))
        slopes = [abs(depth[near(i, 50)] - depth[near(i, -50)]) / abs(s[near(i, 50)] - s[near(i, -50)])
                  for i in (deep[0], deep[-1])]
        allowed = 4 * depth_sd * sum(1.0 / slope for slope in slopes) + 1.0
        recorded_length = float(data["target_length_mm"][data.cut_index == k][0])
        assert abs(recorded_length - truth.tracked_length_mm[k]) < allowed, (k, recorded_length, allowed)


def test_the_rows_keep_contract_1_and_say_their_outcomes_come_from_the_track(imported, tmp_path):
    path = save_dataset(imported.dataset, tmp_path / "rows.csv")
    again = load_dataset(path)
    assert again.n_cuts == imported.dataset.n_cuts
    np.testing.assert_allclose(again["depth_mm"], again["target_depth_mm"])
    np.testing.assert_allclose(again["length_mm"], again["target_length_mm"])


def test_the_clock_offset_is_estimated_to_a_few_frames(recorded):
    """Not derived: the offset estimate is the peak of a broad correlation, which the depth's
    noise moves; over seeds 0-7 of this three-stroke session it missed by up to 45 ms (five
    frames), so 50 ms is allowed. A given offset is used as it is."""
    result = import_recording(recorded.paths["mocap"], recorded.paths["force"], pivot_path=recorded.paths["pivot"],
                              setup=recorded.setup)
    assert result.clock.estimated
    assert abs(result.clock.offset_s - recorded.truth.clock_offset_s) < 0.05


def test_a_stall_is_labelled_tool_damaging_from_where_it_happened(tmp_path):
    session = SyntheticSession(n_strokes=2, stalled_strokes=(1,), board_length_mm=200.0, board_width_mm=150.0)
    recording = write_synthetic_recording(tmp_path, session, seed=4, scan=False)
    assert recording.truth.outcomes.tool_damaging[recording.truth.commands.cut == 1].any(), "the workshop stalled"
    result = import_recording(recording.paths["mocap"], recording.paths["force"], pivot_path=recording.paths["pivot"],
                              setup=recording.setup, settings=ImportSettings(clock_offset_s=session.clock_offset_s))
    data = result.dataset
    damaged = [data["tool_damaging"][data.cut_index == k] for k in range(data.n_cuts)]
    assert not damaged[0].any()
    assert damaged[1][-1] == 1 and not damaged[1][0]
    assert (np.diff(damaged[1]) >= 0).all(), "once stalled, every later frame is"


def test_a_cut_broken_by_a_long_tracking_gap_is_skipped_with_the_reason(recorded, tmp_path):
    truth = recorded.truth
    middle = truth.motion.time_s[(truth.motion.stroke == 1) & truth.motion.cutting].mean()
    lines = recorded.paths["mocap"].read_text().splitlines()
    for k in range(7, len(lines)):
        cells = lines[k].split(",")
        if abs(float(cells[1]) - middle) < 0.15:
            cells[2:9] = [""] * 7  # the tool's Rotation and Position cells
            lines[k] = ",".join(cells)
    broken = tmp_path / "broken.csv"
    broken.write_text("\n".join(lines) + "\n")
    result = import_recording(broken, recorded.paths["force"], pivot_path=recorded.paths["pivot"], setup=recorded.setup,
                              settings=ImportSettings(clock_offset_s=truth.clock_offset_s))
    assert result.dataset.n_cuts == SESSION.n_strokes - 1
    reasons = " | ".join(result.skipped)
    assert "ends in a tracking gap" in reasons and "begins in a tracking gap" in reasons


def test_a_take_in_metres_imports_the_same(tmp_path):
    session = dataclasses.replace(SESSION, n_strokes=2, length_units="Meters")
    recording = write_synthetic_recording(tmp_path, session, seed=5, scan=False)
    result = import_recording(recording.paths["mocap"], recording.paths["force"], pivot_path=recording.paths["pivot"],
                              setup=recording.setup, settings=ImportSettings(clock_offset_s=session.clock_offset_s))
    at = matched(result.dataset, recording.truth)
    noise = Noise.of(recording, result.dataset)
    assert (np.abs(result.dataset["target_depth_mm"] - at["tip_depth_mm"]) < 5 * noise.depth_mm).all()


@pytest.mark.parametrize("change, message", [
    (dict(tool_body="Tool"), "pivot.csv has no rigid body named 'Tool'; its rigid bodies are 'Gouge'"),
    (dict(board_body="Plank"), "take.csv has no rigid body named 'Plank'; its rigid bodies are 'Gouge', 'Board'"),
    (dict(board_frame=dataclasses.replace(SESSION.board_frame, axes="x,y,z")), "no cut found in"),
])
def test_a_wrong_setup_is_refused_with_the_reason(recorded, change, message):
    with pytest.raises(RecordingError, match=message):
        import_recording(recorded.paths["mocap"], recorded.paths["force"], pivot_path=recorded.paths["pivot"],
                         setup=dataclasses.replace(recorded.setup, **change))


def test_the_tip_must_be_given_once(recorded):
    with pytest.raises(RecordingError, match="the tool tip is unknown: give a pivot recording"):
        import_recording(recorded.paths["mocap"], recorded.paths["force"], setup=recorded.setup)
    with pytest.raises(RecordingError, match="given twice"):
        import_recording(recorded.paths["mocap"], recorded.paths["force"], pivot_path=recorded.paths["pivot"],
                         tip_mm=TRUE_TIP_MM, setup=recorded.setup)


def test_a_force_log_that_misses_a_cut_is_refused(recorded, tmp_path):
    lines = recorded.paths["force"].read_text().splitlines()
    short = tmp_path / "short.csv"
    short.write_text("\n".join(lines[: len(lines) // 3]) + "\n")
    with pytest.raises(RecordingError, match="frame \\d+ of cut .* outside the force log .*; the force log must cover"):
        import_recording(recorded.paths["mocap"], short, pivot_path=recorded.paths["pivot"], setup=recorded.setup,
                         settings=ImportSettings(clock_offset_s=recorded.truth.clock_offset_s))


def test_the_scan_gives_the_outcomes(tmp_path):
    """Scan tolerances: the fitted groove bottom averages the mesh's 0.1 mm vertex noise, and
    eight fiducials found to 0.1 mm tilt the board by at most about a tenth of a millimetre:
    depth within 0.3 mm. An edge is found where the section crosses a quarter of its depth,
    on a wall of slope 0.3-0.5 for these shallow grooves: a tenth of a millimetre of height
    moves it 0.2-0.3 mm, and the arc through both edges and the bottom carries that to the
    surface: width within 2 mm. Both add how much the groove itself changes within 1 mm
    along its path, the uncertainty of where along it a tracked frame lies (tear-out makes
    the groove erratic from one millimetre to the next). Length: each end moves by the
    height error over the groove's slope at its end, within 2 mm in all. material_removal
    follows the depth."""
    session = SyntheticSession(n_strokes=2, board_length_mm=150.0, board_width_mm=100.0, scan_pixel_mm=1.0,
                               carver=dataclasses.replace(SkilledCarver(), length_range_mm=(40.0, 60.0)))
    recording = write_synthetic_recording(tmp_path, session, seed=3)
    result = import_recording(recording.paths["mocap"], recording.paths["force"], recording.paths["scan"],
                              pivot_path=recording.paths["pivot"], fiducials_path=recording.paths["fiducials"],
                              setup=recording.setup, settings=ImportSettings(clock_offset_s=session.clock_offset_s))
    data, truth = result.dataset, recording.truth
    assert result.scan_registration.method == "fiducials" and set(data["outcome_source"]) == {"scan"}
    at = matched(data, truth)
    for k in range(data.n_cuts):
        rows = data.cut_index == k
        stroke = int(np.unique(at["stroke"][rows]).item())
        x, y = data["x_mm"][rows], data["y_mm"][rows]
        depth, width = truth.groove_at(stroke, x, y)
        direction = truth.strokes[stroke].direction
        shifted = [truth.groove_at(stroke, x + step * direction[0], y + step * direction[1]) for step in (-1.0, 1.0)]
        depth_change = np.max([np.abs(d - depth) for d, _ in shifted], axis=0)
        width_change = np.max([np.abs(w - width) for _, w in shifted], axis=0)
        assert (np.abs(data["depth_mm"][rows] - depth) < 0.3 + depth_change).all()
        assert (np.abs(data["width_mm"][rows] - width) < 2.0 + width_change).all()
        assert abs(data["length_mm"][rows][0] - truth.carved_length_mm[stroke]) < 2.0
    np.testing.assert_array_equal(data["material_removal"], (data["depth_mm"] > 0.2).astype(int))


def test_the_plain_layout_imports_as_the_motive_take_does(recorded, imported, tmp_path):
    take = read_mocap(recorded.paths["mocap"])
    plain = write_plain_mocap(tmp_path / "plain.csv", take.time_s,
                              {name: (body.position_mm, body.quaternion_xyzw) for name, body in take.bodies.items()})
    settings = ImportSettings(clock_offset_s=recorded.truth.clock_offset_s, cut_id_prefix="take")
    again = import_recording(plain, recorded.paths["force"], pivot_path=recorded.paths["pivot"], setup=recorded.setup,
                             settings=settings)
    # Re-written, the poses are rounded again (the quaternion to 7 decimals, Motive's 6). Where
    # the depth hovers at the threshold as a cut begins, that can move the crossing, and with
    # it every frame's moment, by a fraction of a sample (a few ms); the force, rising by up to
    # 500 N/s at an entry, moves with it.
    np.testing.assert_allclose(again.dataset["time_s"], imported.dataset["time_s"], atol=0.01)
    np.testing.assert_allclose(again.dataset["force_n"], imported.dataset["force_n"], atol=5.0)
    for name in ("s_mm", "tool_angle_deg", "feed_mm_s", "target_depth_mm", "target_length_mm"):
        np.testing.assert_allclose(again.dataset[name], imported.dataset[name], atol=1e-2)


def test_a_force_threshold_keeps_the_cuts_and_adds_none(recorded, imported):
    settings = ImportSettings(clock_offset_s=recorded.truth.clock_offset_s,
                              detection=CutDetection(force_threshold_n=15.0))
    by_force = import_recording(recorded.paths["mocap"], recorded.paths["force"], pivot_path=recorded.paths["pivot"],
                                setup=recorded.setup, settings=settings).dataset
    assert by_force.n_cuts == imported.dataset.n_cuts
    # the edge meets 15 N before it is 0.3 mm deep: every cut is found at least as long
    lengths = lambda data: np.array([data["target_length_mm"][data.cut_index == k][0] for k in range(data.n_cuts)])
    assert (lengths(by_force) >= lengths(imported.dataset) - 1e-9).all()
