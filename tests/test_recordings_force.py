"""Force logs: read and refused, put on the motion-capture clock, and the stall rule."""

import numpy as np
import pytest

from nets.errors import RecordingError
from nets.recordings.clock import estimate_clock_offset
from nets.recordings.force_log import ForceLog, read_force_log, write_force_log
from nets.recordings.stall import StallRule
from nets.recordings.tip_track import TipTrack


def test_the_resultant_comes_back_from_the_components(tmp_path):
    rng = np.random.default_rng(0)
    time = np.arange(200) / 1000.0
    force = rng.normal(0.0, 30.0, (200, 3))
    log = read_force_log(write_force_log(tmp_path / "force.csv", time, force, rng.normal(0.0, 1.0, (200, 3))))
    # written with 3 decimals: the resultant within 1e-3 N
    np.testing.assert_allclose(log.force_n, np.linalg.norm(force, axis=1), atol=1e-3)
    np.testing.assert_allclose(log.time_s, time, atol=1e-4)
    assert log.sample_rate_hz == pytest.approx(1000.0)


@pytest.mark.parametrize("text, message", [
    ("time_s,fx_n,fy_n\n0,1,2\n", "has no fz_n column; a force log needs time_s,fx_n,fy_n,fz_n"),
    ("time_s,fx_n,fy_n,fz_n\n0,1,2,3\n", "has 1 sample\\(s\\); it needs at least 2"),
    ("time_s,fx_n,fy_n,fz_n\n0,1,2,3\n0.001,1,,3\n", "fy_n in line 3, column 3 of .* is empty"),
    ("time_s,fx_n,fy_n,fz_n\n0,1,2,3\n0.001,1,2,inf\n", "fz_n in line 3, column 4 of .* is 'inf'"),
    ("time_s,fx_n,fy_n,fz_n\n0,1,2,3\n0.002,1,2,3\n0.001,1,2,3\n",
     "time_s in line 4 of force log .* is 0.001 s, not after 0.002 s in line 3; time must strictly increase"),
    ("", "force log .* is empty"),
])
def test_a_malformed_force_log_is_refused_naming_line_column_and_value(tmp_path, text, message):
    path = tmp_path / "force.csv"
    path.write_text(text)
    with pytest.raises(RecordingError, match=message):
        read_force_log(path)


def test_the_force_about_a_moment_is_the_mean_of_its_window():
    log = ForceLog(np.arange(10) * 0.01, np.arange(10.0))
    np.testing.assert_allclose(log.mean_around(np.array([0.05, 0.055]), 0.021), [5.0, 5.5])
    # a window that holds no sample falls back on interpolation
    np.testing.assert_allclose(log.mean_around(np.array([0.055]), 0.001), [5.5])


def strokes(offset_s, noise_n=0.0, seed=0):
    """A tip that dips into the wood three times, and the force log it leaves on another clock."""
    t = np.arange(0.0, 12.0, 1.0 / 120.0)
    depth = np.zeros_like(t)
    for start in (1.0, 4.5, 8.0):
        inside = (t > start) & (t < start + 2.5)
        depth[inside] = 2.0 * np.sin(np.pi * (t[inside] - start) / 2.5) ** 0.5
    depth = np.where(depth > 0, depth, -3.0)
    tip = TipTrack(t, np.column_stack([t, 0 * t, -depth]), np.tile([0.0, 0.0, 1.0], (t.size, 1)), np.ones(t.size))
    sensor_t = np.arange(-1.0, 13.0, 0.001) - offset_s
    true = 40.0 * np.clip(np.interp(sensor_t + offset_s, t, depth), 0.0, None) ** 1.5 + 2.0
    rng = np.random.default_rng(seed)
    return tip, ForceLog(sensor_t, np.abs(true + rng.normal(0.0, noise_n, true.size)))


@pytest.mark.parametrize("offset_s", [-1.3, 0.0, 0.437, 2.9])
def test_cross_correlation_finds_the_clock_offset(offset_s):
    """Noise-free, a force that is a nonlinear function of the depth peaks at the true lag:
    the parabola between 2 ms grid points leaves well under 1 ms."""
    tip, log = strokes(offset_s)
    alignment = estimate_clock_offset(log, tip)
    assert alignment.offset_s == pytest.approx(offset_s, abs=1e-3)
    assert alignment.correlation > 0.9


def test_a_force_log_that_does_not_follow_the_tip_is_refused():
    tip, _ = strokes(0.0)
    rng = np.random.default_rng(1)
    unrelated = ForceLog(np.arange(-1.0, 13.0, 0.001), np.abs(rng.normal(0.0, 5.0, 14000)))
    with pytest.raises(RecordingError, match="at best with correlation 0.\\d\\d .* it must reach 0.5 to be trusted"):
        estimate_clock_offset(unrelated, tip)
    flat = ForceLog(np.arange(-1.0, 13.0, 0.001), np.full(14000, 3.0))
    with pytest.raises(RecordingError, match="the force of <memory> is flat"):
        estimate_clock_offset(flat, tip)


def test_a_stall_is_force_above_its_limit_while_the_tip_stops():
    t = np.arange(0.0, 3.0, 0.01)
    speed = np.where(t < 2.0, 20.0, 0.5)
    tip = TipTrack(t, np.zeros((t.size, 3)), np.tile([0.0, 0.0, 1.0], (t.size, 1)), speed)
    hard = ForceLog(t, np.where(t < 1.0, 90.0, 240.0))
    rule = StallRule()
    assert rule.first_stall_s(tip, hard, 0.0, 3.0) == pytest.approx(2.0)
    # pushed hard but still moving, or stopped without a push: no stall
    assert rule.first_stall_s(tip, hard, 0.0, 1.95) is None
    assert rule.first_stall_s(tip, ForceLog(t, np.full(t.size, 90.0)), 0.0, 3.0) is None
    with pytest.raises(RecordingError, match="stall force_n is -1.0; it must be > 0 N"):
        StallRule(force_n=-1.0)


@pytest.mark.parametrize("cell", ["1_2", "\uff11\uff12"])
def test_a_recording_cell_that_float_would_misread_is_refused(cell):
    """Python's float reads 1_2 and fullwidth digits as 12 (issue 14)."""
    from nets.recordings.csv_cells import numeric_cells

    with pytest.raises(RecordingError, match=f"fx_n in line 3, column 2 of log.csv is '{cell}'; it must be a finite"):
        numeric_cells(["0.5", cell], "fx_n", 1, [2, 3], "log.csv", allow_empty=False)
