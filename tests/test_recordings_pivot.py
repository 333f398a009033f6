"""Tool-tip calibration from a pivot recording: a known tip comes back, degenerate recordings are refused."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from nets.errors import RecordingError
from nets.recordings.pivot import calibrate_pivot
from nets.recordings.synthetic_markers import TOOL_MARKERS_MM, lost_frames, tip_noise_covariance, track_body
from nets.recordings.tracks import PoseTrack

TIP_MM = np.array([1.5, -2.0, -185.0])
PIVOT_MM = np.array([400.0, 760.0, 250.0])
MARKER_SD_MM = 0.2


def swung(rotation_vectors, sd_mm=MARKER_SD_MM, seed=0, slide_mm=0.0):
    """The tool turned about its held tip, tracked through its markers; the tip may slide."""
    rng = np.random.default_rng(seed)
    rotation = Rotation.from_rotvec(rotation_vectors)
    pivot = PIVOT_MM + slide_mm * np.column_stack([np.linspace(-1.0, 1.0, len(rotation)), np.zeros((len(rotation), 2))])
    lost = lost_frames(len(rotation), rng, 1.0, 120.0)
    body = track_body(rotation, pivot - rotation.apply(TIP_MM), TOOL_MARKERS_MM, sd_mm, lost, rng)
    return PoseTrack("Tool", body.position_mm, body.quaternion_xyzw)


def cone(n=720, tilt_deg=20.0, roll_deg=30.0):
    t = np.arange(n) / 120.0
    tilt = np.deg2rad(tilt_deg + 8.0 * np.sin(2 * np.pi * 0.3 * t))
    azimuth = 2 * np.pi * 0.25 * t
    roll = np.deg2rad(roll_deg) * np.sin(2 * np.pi * 0.2 * t)
    return np.column_stack([tilt * np.cos(azimuth), tilt * np.sin(azimuth), roll])


def test_noise_free_pivot_recovers_the_tip_exactly():
    calibration = calibrate_pivot(swung(cone(), sd_mm=0.0))
    np.testing.assert_allclose(calibration.tip_mm, TIP_MM, atol=1e-9)
    np.testing.assert_allclose(calibration.pivot_mm, PIVOT_MM, atol=1e-9)
    assert calibration.residual_rms_mm < 1e-9


def test_tracked_pivot_recovers_the_tip_within_its_noise():
    """Oracle: the least-squares tip error is about the tip's tracking noise over the root of the
    sample count, amplified by how little the rotations spread: each sample's tip scatters by
    the marker layout's tip noise (sqrt of the covariance's trace, about 0.8 mm), and ~700
    samples spread over +-20 deg determine it to about 0.8 / sqrt(700) / sin(20 deg) = 0.09 mm.
    Allowed: 4 times that. The residual's RMS is the tip noise itself, within 10 %."""
    track = swung(cone(), seed=3)
    calibration = calibrate_pivot(track)
    covariance, _ = tip_noise_covariance(TOOL_MARKERS_MM, TIP_MM, MARKER_SD_MM)
    per_sample = float(np.sqrt(np.trace(covariance)))
    expected_error = per_sample / np.sqrt(calibration.n_samples) / np.sin(np.deg2rad(20.0))
    assert np.linalg.norm(calibration.tip_mm - TIP_MM) < 4.0 * expected_error
    assert calibration.residual_rms_mm == pytest.approx(per_sample, rel=0.1)
    assert calibration.n_samples == int(track.tracked.sum())


def test_rotation_about_one_axis_is_refused():
    n = 600
    about_shaft = np.column_stack([np.zeros(n), np.zeros(n), np.deg2rad(60.0) * np.sin(np.linspace(0, 6, n))])
    message = r"turns the tool by only 0.00 deg \(RMS\) .* direction \(-?0.00, -?0.00, -?1.00\); .* needs >= 10 deg"
    with pytest.raises(RecordingError, match=message):
        calibrate_pivot(swung(about_shaft, sd_mm=0.0))


def test_too_little_rotation_is_refused():
    with pytest.raises(RecordingError, match=r"turns the tool by only [0-9.]+ deg .* needs >= 10 deg"):
        calibrate_pivot(swung(cone(tilt_deg=3.0, roll_deg=3.0) * 0.5, sd_mm=0.0))


def test_a_sliding_tip_is_refused_by_its_residual():
    with pytest.raises(RecordingError, match=r"leaves an RMS residual of [0-9.]+ mm; it must be <= 1.5 mm"):
        calibrate_pivot(swung(cone(), slide_mm=10.0))


def test_too_few_samples_are_refused():
    with pytest.raises(RecordingError, match="has 5 tracked sample\\(s\\) of rigid body 'Tool'; .* at least 10"):
        calibrate_pivot(swung(cone(n=5), sd_mm=0.0))


def test_the_marker_layout_predicts_the_tracked_tip_noise():
    """Oracle for the tolerances of the import tests: the first-order covariance of a tip on a
    rigid fit (tip_noise_covariance) against the scatter of 20 000 simulated fits; with that
    many samples a standard deviation is known to 0.5 %, so 5 % is allowed."""
    rng = np.random.default_rng(7)
    n = 20000
    truth = Rotation.from_rotvec(rng.normal(0.0, 0.5, (n, 3)))
    body = track_body(truth, np.zeros((n, 3)), TOOL_MARKERS_MM, MARKER_SD_MM, np.zeros(n, dtype=bool), rng)
    fitted = Rotation.from_quat(body.quaternion_xyzw)
    # the tip's error, taken back into the body's frame where the prediction is made
    error = truth.inv().apply(fitted.apply(TIP_MM) + body.position_mm - truth.apply(TIP_MM))
    turn = (truth.inv() * fitted).as_rotvec()
    tip, rotation = tip_noise_covariance(TOOL_MARKERS_MM, TIP_MM, MARKER_SD_MM)
    np.testing.assert_allclose(np.sqrt(np.diag(np.cov(error.T))), np.sqrt(np.diag(tip)), rtol=0.05)
    np.testing.assert_allclose(np.sqrt(np.diag(np.cov(turn.T))), np.sqrt(np.diag(rotation)), rtol=0.05)
    # the figures docs/recordings.md quotes: 0.10 mm along the shaft, 0.58 mm across it, and a
    # turn of the shaft (about an axis square to it) of 0.18 deg
    shaft = -TIP_MM / np.linalg.norm(TIP_MM)
    square = np.linalg.svd(np.eye(3) - np.outer(shaft, shaft))[0][:, :2]
    assert np.sqrt(shaft @ tip @ shaft) == pytest.approx(0.10, abs=0.005)
    assert np.sqrt(np.linalg.eigvalsh(square.T @ tip @ square).max()) == pytest.approx(0.58, abs=0.005)
    assert np.rad2deg(np.sqrt(np.linalg.eigvalsh(square.T @ rotation @ square).max())) == pytest.approx(0.18, abs=0.005)
