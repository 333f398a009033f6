"""The geometry of an import: board and tool frames, the tip track, the cuts and their frames."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from nets.errors import RecordingError
from nets.recordings.board_frame import BoardFrame, ClampedBoard
from nets.recordings.cut_detection import CutDetection, CutSpan, find_cuts
from nets.recordings.cut_frames import cut_frames
from nets.recordings.tip_track import Smoothing, TipTrack, track_tip
from nets.recordings.tool_geometry import ToolGeometry
from nets.recordings.tracks import PoseTrack


def test_the_board_frame_is_the_named_body_axes_about_the_corner():
    frame = BoardFrame("-y,x,z", origin_mm=(10.0, 20.0, 30.0))
    points = np.random.default_rng(0).normal(0.0, 100.0, (5, 3))
    # independently: board x is body -y, board y is body x, board z is body z
    expected = np.column_stack([-(points[:, 1] - 20.0), points[:, 0] - 10.0, points[:, 2] - 30.0])
    np.testing.assert_allclose(frame.from_body(points), expected)


@pytest.mark.parametrize("axes, message", [
    ("x,y,y", "do not form a right-handed frame"),
    ("x,z,y", "do not form a right-handed frame"),
    ("x,y", "must name three body axes"),
    ("x,w,z", "'w' is not an axis"),
])
def test_a_board_frame_that_is_not_right_handed_is_refused(axes, message):
    with pytest.raises(RecordingError, match=message):
        BoardFrame(axes)


def test_a_board_that_moved_is_refused_and_a_still_one_averaged():
    n = 50
    rotation = Rotation.from_rotvec(np.tile([0.0, 0.0, 0.2], (n, 1))).as_quat()
    still = PoseTrack("Board", np.tile([100.0, 0.0, 0.0], (n, 1)) + np.linspace(-0.5, 0.5, n)[:, None], rotation)
    board = ClampedBoard.from_track(still, BoardFrame())
    np.testing.assert_allclose(board.origin_mm, [100.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(board.to_board(np.array([[100.0, 0.0, 5.0]])), [[0.0, 0.0, 5.0]], atol=1e-9)
    moved = PoseTrack("Board", np.column_stack([np.linspace(0.0, 8.0, n), np.zeros((n, 2))]), rotation)
    with pytest.raises(RecordingError, match=r"the board \('Board'\) moved by 4 mm from its mean pose at sample 0 .* "
                                             "within 2 mm: clamp the board"):
        ClampedBoard.from_track(moved, BoardFrame())


def test_the_shaft_runs_from_the_tip_to_the_body_origin_or_along_a_named_axis():
    turn = Rotation.from_rotvec([0.0, np.pi / 2, 0.0])  # body z turns onto volume x
    track = PoseTrack("Tool", [[1.0, 2.0, 3.0]], turn.as_quat()[None])
    tip, shaft = ToolGeometry((0.0, 0.0, -180.0)).in_volume(track)
    np.testing.assert_allclose(tip, [[1.0 - 180.0, 2.0, 3.0]], atol=1e-9)
    np.testing.assert_allclose(shaft, [[1.0, 0.0, 0.0]], atol=1e-12)
    _, along_y = ToolGeometry((0.0, 0.0, -180.0), shaft_axis="-y").in_volume(track)
    np.testing.assert_allclose(along_y, [[0.0, -1.0, 0.0]], atol=1e-12)
    with pytest.raises(RecordingError, match="needs it >= 10 mm away, or name the shaft axis"):
        ToolGeometry((1.0, 0.0, 0.0))


def test_short_gaps_are_bridged_and_long_ones_stay_gaps():
    rate = 100.0
    t = np.arange(200) / rate
    position = np.column_stack([10.0 * t, np.zeros(200), np.full(200, 180.0)])
    position[50:55] = np.nan    # 0.05 s: bridged
    position[100:130] = np.nan  # 0.3 s: a gap
    track = PoseTrack("Tool", position, np.tile([0.0, 0.0, 0.0, 1.0], (200, 1)))
    tip = track_tip(t, rate, track, ToolGeometry((0.0, 0.0, -180.0)),
                    ClampedBoard(Rotation.identity(), np.zeros(3)), Smoothing(max_gap_s=0.1))
    assert tip.tracked[50:55].all() and not tip.tracked[100:130].any()
    np.testing.assert_allclose(tip.tip_mm[52], [10.0 * t[52], 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(tip.speed_mm_s[tip.tracked], 10.0, atol=1e-9)


def line_track(depth, shaft=None, speed=20.0):
    """A tip moving along x at ``speed`` mm/s at the given depths, sampled at 100 Hz."""
    t = np.arange(depth.size) / 100.0
    tip = np.column_stack([speed * t, np.zeros_like(t), -depth])
    shaft = np.tile([0.0, 0.0, 1.0], (t.size, 1)) if shaft is None else shaft
    return TipTrack(t, tip, shaft, np.full(t.size, speed))


def test_cuts_are_found_by_depth_merged_across_flicker_and_skipped_with_reasons():
    depth = np.full(600, -2.0)
    depth[100:200] = 1.0
    depth[204:250] = 1.0      # 0.04 s after the first run: the same cut
    depth[400:402] = 1.0      # a touch
    depth[595:] = 1.0         # still in the wood when the take ends
    cuts, skipped = find_cuts(line_track(depth))
    assert len(cuts) == 1 and cuts[0].start_s == pytest.approx(0.99 + 0.01 * 2.3 / 3.0)
    assert any("a touch shorter than min_length_mm" in reason for reason in skipped)
    assert any("runs off the end of the take" in reason for reason in skipped)


def test_a_force_threshold_finds_a_cut_the_depth_misses():
    depth = np.full(300, -0.5)
    force = np.where((np.arange(300) > 100) & (np.arange(300) < 200), 40.0, 0.0)
    track = line_track(depth)
    assert find_cuts(track)[0] == []
    cuts, _ = find_cuts(track, CutDetection(force_threshold_n=10.0), force)
    assert len(cuts) == 1


@pytest.mark.parametrize("heading_deg, grain_direction_deg, grain_angle_deg", [
    (0.0, 0.0, 0.0), (180.0, 0.0, 180.0), (90.0, 0.0, 90.0), (-170.0, 170.0, 20.0), (30.0, -60.0, 90.0),
])
def test_frames_carry_the_tool_angle_and_grain_angle_of_their_heading(heading_deg, grain_direction_deg,
                                                                        grain_angle_deg):
    """Oracle: a shaft leaning back from the heading by 25 deg and aside by any amount has a
    tool angle of 25 deg in the vertical plane of the heading (its side lean is not in that
    plane): shaft = (-cos 25 h + sin 25 z) + 0.3 n, normalised, with n square to h."""
    n = 300
    h = np.deg2rad(heading_deg)
    heading, side = np.array([np.cos(h), np.sin(h), 0.0]), np.array([-np.sin(h), np.cos(h), 0.0])
    shaft = -np.cos(np.deg2rad(25.0)) * heading + np.sin(np.deg2rad(25.0)) * np.array([0.0, 0.0, 1.0]) + 0.3 * side
    shaft /= np.linalg.norm(shaft)
    t = np.arange(n) / 100.0
    tip = np.column_stack([20.0 * t * heading[0], 20.0 * t * heading[1], np.full(n, -1.5)])
    track = TipTrack(t, tip, np.tile(shaft, (n, 1)), np.full(n, 20.0))
    frames = cut_frames(track, CutSpan(0.5, 2.5), 2.0, grain_direction_deg)
    np.testing.assert_allclose(frames["tool_angle_deg"], 25.0, atol=1e-9)
    np.testing.assert_allclose(frames["grain_angle_deg"], grain_angle_deg, atol=1e-9)
    np.testing.assert_allclose(frames["s_mm"], np.arange(20) * 2.0 + 1.0)
    np.testing.assert_allclose(frames["target_length_mm"], 40.0, atol=1e-9)
    np.testing.assert_allclose(frames["target_depth_mm"], 1.5)
    np.testing.assert_allclose(frames["time_s"], 0.5 + frames["s_mm"] / 20.0, atol=1e-9)
