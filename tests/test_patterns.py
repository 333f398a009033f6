"""The dish, terraces, groove and ripples patterns: their shapes against the geometry they promise.

Every pattern's default size, margin and coverage by the layout are checked for all patterns
in test_targets_core.py and test_layout.py; here each new pattern's own claim is checked
against an independent computation (the gouge's circle, the S-curve's headings, the layer
depth of the layout).
"""

import numpy as np
import pytest

from robot_model.gouge import DEFAULT_GOUGE
from targets.board import Board
from targets.errors import TargetError
from targets.layout import LayoutSettings
from targets.patterns import _MARGIN_MM, PATTERNS, pattern, s_curve

NEW = ["dish", "terraces", "groove", "ripples"]
R_MM = DEFAULT_GOUGE.radius_mm


def slope_deg(hf):
    gy, gx = np.gradient(hf.depth_mm, hf.pixel_mm)
    return np.degrees(np.arctan(np.hypot(gx, gy)))


@pytest.mark.parametrize("pixel_mm", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("name", NEW)
def test_a_new_pattern_is_finite_within_its_depth_and_leaves_the_margin_uncut(name, pixel_mm):
    hf = pattern(name, pixel_mm=pixel_mm)
    depth = PATTERNS[name][1]
    assert hf.shape == (round(200 / pixel_mm), round(300 / pixel_mm))
    assert np.isfinite(hf.depth_mm).all()
    assert hf.depth_mm.min() >= 0.0 and 0.9 * depth < hf.max_depth_mm <= depth + 1e-9
    m = round(_MARGIN_MM / pixel_mm)
    assert not hf.depth_mm[:m].any() and not hf.depth_mm[-m:].any()
    assert not hf.depth_mm[:, :m].any() and not hf.depth_mm[:, -m:].any()
    assert np.array_equal(hf.depth_mm, pattern(name, pixel_mm=pixel_mm).depth_mm)


@pytest.mark.parametrize("name", NEW)
def test_a_new_pattern_fits_another_board_and_scales_with_its_depth(name):
    board = Board(240, 160, 30)
    hf = pattern(name, pixel_mm=1.0, depth_mm=2.0, board=board)
    assert hf.shape == (160, 240) and hf.board == board
    assert 1.8 < hf.max_depth_mm <= 2.0 + 1e-9
    m = round(_MARGIN_MM)
    assert not hf.depth_mm[:m].any() and not hf.depth_mm[:, -m:].any()


@pytest.mark.parametrize("name, message", [
    ("dish", "the dish needs a board longer and wider than"),
    ("terraces", "the terraces need a board longer and wider than"),
    ("groove", "the S-curve's half circles would be"),
    ("ripples", "the ripples need a board at least"),
])
def test_a_board_too_small_for_a_new_pattern_is_refused(name, message):
    with pytest.raises(TargetError, match=message):
        pattern(name, pixel_mm=1.0, board=Board(30, 30, 40))


def test_the_dish_is_deeper_than_two_layers_and_a_gouge_can_follow_its_walls():
    hf = pattern("dish")
    layer = LayoutSettings().max_cut_mm
    assert hf.max_depth_mm > 2 * layer
    slope = slope_deg(hf)
    # The lip's wall is the gouge's section 1 mm deep, steepest at the board: atan(u / (R - h))
    # with u = sqrt(2 R h - h^2), 25.8 deg; the bowl inside it, pi (6 - 1) / 120 mm, 7.5 deg.
    lip_wall = np.degrees(np.arctan(np.sqrt(2 * R_MM - 1.0) / (R_MM - 1.0)))
    assert slope.max() <= lip_wall + 1e-9 and lip_wall < 30.0
    bowl = hf.depth_mm > 1.0 + 0.05
    assert slope[bowl].max() == pytest.approx(np.degrees(np.arctan(np.pi * 5.0 / 120.0)), abs=0.1)


def test_the_dish_is_an_ellipse_about_200_by_120_mm_centred_on_the_board():
    hf = pattern("dish", pixel_mm=0.5)
    cut = hf.depth_mm > 0
    columns, rows = np.flatnonzero(cut.any(axis=0)), np.flatnonzero(cut.any(axis=1))
    x = (columns[[0, -1]] + np.array([0.0, 1.0])) * hf.pixel_mm
    y = (rows[[0, -1]] + np.array([0.0, 1.0])) * hf.pixel_mm
    # The rim is 200 x 120 mm; the lip's wall reaches 4.4 mm beyond it each side.
    assert np.allclose(x, [150 - 104.4, 150 + 104.4], atol=0.6) and np.allclose(y, [100 - 64.4, 100 + 64.4], atol=0.6)
    i, j = np.unravel_index(np.argmax(hf.depth_mm), hf.shape)
    assert abs((j + 0.5) * 0.5 - 150) <= 0.5 and abs((i + 0.5) * 0.5 - 100) <= 0.5


def test_the_terraces_are_three_flat_levels():
    hf = pattern("terraces", pixel_mm=0.5)
    levels = np.array([1.5, 3.0, 4.5])
    for level in levels:
        assert np.count_nonzero(np.isclose(hf.depth_mm, level, atol=1e-9)) * 0.25 > 2000   # mm^2 of flat floor
    on_a_level = np.isclose(hf.depth_mm[..., None], np.r_[0.0, levels], atol=1e-9).any(axis=-1)
    # The rest is walls, 5.3 mm wide along 1.9 m of rectangle edges: 17 % of the board (a little
    # more in whole pixels).
    assert 0.80 < on_a_level.mean() < 0.84
    assert pattern("terraces", pixel_mm=1.0, depth_mm=3.0).depth_mm.max() == pytest.approx(3.0)


def test_each_terrace_wall_is_the_gouge_s_round_section():
    hf = pattern("terraces", pixel_mm=0.5)
    row = hf.depth_mm[hf.shape[0] // 2]   # y = 100 mm, across every wall on the way in along x
    x = (np.arange(row.size) + 0.5) * hf.pixel_mm
    walls = 0
    for lower in (1.5, 3.0, 4.5):
        upper = lower - 1.5
        wall = np.flatnonzero((row < lower - 1e-9) & (row > upper + 1e-9) & (x < 150))
        # A circle of the gouge's radius rising from the lower level: the offset from the foot
        # of the wall that each depth implies grows exactly as x does.
        rise = lower - row[wall]
        offset = np.sqrt(2 * R_MM * rise - rise**2)
        assert np.allclose(np.diff(offset), -hf.pixel_mm, atol=1e-9)
        assert offset.max() <= np.sqrt(2 * R_MM * 1.5 - 1.5**2) + 1e-9   # 5.27 mm wide
        walls += 1
    assert walls == 3


def test_the_groove_follows_an_s_curve_whose_heading_turns_through_180_deg():
    board = Board()
    half_width = 0.5 * float(DEFAULT_GOUGE.width_at_depth(3.0))
    x, y = s_curve(board, 15.0 + half_width)
    heading = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
    assert np.degrees(heading.max() - heading.min()) >= 180.0 - 1e-9
    assert np.degrees(np.abs(np.diff(heading)).sum()) >= 360.0 - 1e-6   # one way, then back
    assert np.degrees(np.abs(heading)).max() <= 90.0 + 1e-9               # never against the grain (x)
    hf = pattern("groove", pixel_mm=0.5)
    along = np.r_[0.0, np.cumsum(np.hypot(np.diff(x), np.diff(y)))]
    past_ramps = (along > 15.0) & (along < along[-1] - 15.0)
    # Its bottom lies on the centre line: within half a pixel's diagonal of it, the circle sags 0.01 mm.
    assert np.allclose(hf.depth_at(x[past_ramps], y[past_ramps]), 3.0, atol=0.01)
    assert hf.depth_at(x[0], y[0]) == pytest.approx(0.0, abs=0.25) and hf.max_depth_mm <= 3.0 + 1e-9


def test_across_the_groove_is_the_gouge_s_section():
    hf = pattern("groove", pixel_mm=0.5)
    # Across the top of the first half circle (centre x 100, y 120, radius 50 mm): along y at x = 100.
    column = hf.depth_mm[:, round(100 / 0.5)]
    y = (np.arange(column.size) + 0.5) * 0.5
    x_offset = 100.25 - 100.0
    offset = np.hypot(x_offset, y - 120.0) - 50.0
    near = (np.abs(offset) < 7.0) & (y > 120.0)
    expected = 3.0 - (R_MM - np.sqrt(R_MM**2 - offset[near] ** 2))
    # The centre line is a polyline of 1 mm chords, 0.0025 mm inside the circle at most.
    assert np.allclose(column[near], expected, atol=0.01)


def test_the_ripples_run_across_the_grain_from_a_shallow_base():
    hf = pattern("ripples", pixel_mm=0.5)
    band = hf.depth_mm[160:240]   # y 80 to 120 mm, far from the walls
    assert np.allclose(band, band[0], atol=1e-12)   # crests and troughs run along y
    profile = band[0][(hf.x_mm > 40) & (hf.x_mm < 260)]
    assert profile.min() == pytest.approx(0.6, abs=0.01) and profile.max() == pytest.approx(2.6, abs=0.01)
    troughs = np.flatnonzero((profile[1:-1] > profile[:-2]) & (profile[1:-1] >= profile[2:]))
    assert len(troughs) == 6
    # The troughs curve more gently than the gouge's radius, so its round bottom reaches them.
    curvature = np.abs(np.diff(profile, 2)).max() / 0.5**2
    assert 1.0 / curvature > 2 * R_MM
