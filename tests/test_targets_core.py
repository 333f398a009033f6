"""Boards, heightfields, built-in patterns and surface metrics."""

import re

import numpy as np
import pytest

from targets.board import Board
from targets.carving import Stroke
from targets.errors import TargetError
from targets.heightfield import Heightfield
from targets.io import load_target, save_target
from targets.layout import LayoutSettings
from targets.metrics import surface_error
from targets.patterns import PATTERNS, pattern


@pytest.mark.parametrize("name", sorted(PATTERNS))
def test_patterns_are_carvable_reliefs_on_the_default_board(name):
    hf = pattern(name)
    assert hf.shape == (400, 600) and hf.pixel_mm == 0.5
    assert hf.board == Board()
    assert 0.9 * PATTERNS[name][1] < hf.max_depth_mm <= PATTERNS[name][1] + 1e-9
    assert hf.depth_mm[0, :].max() < 0.05 and hf.depth_mm[:, -1].max() < 0.05   # a margin of uncarved board


def test_pattern_options_scale_it():
    assert pattern("waves", depth_mm=2.0).max_depth_mm == pytest.approx(2.0, rel=1e-3)
    small = pattern("rosette", pixel_mm=1.0, board=Board(120, 100, 30))
    assert small.shape == (100, 120)


@pytest.mark.parametrize("kwargs, message", [
    (dict(name="spiral"), "pattern 'spiral' is unknown; the built-in patterns are dish, flutes, groove, ripples, "
                          "rosette, scallops, terraces, waves"),
    (dict(name="waves", depth_mm=-1.0), "pattern depth is -1.0; it must be a finite number > 0 mm"),
    (dict(name="waves", pixel_mm=0.0), "pixel size 0.0 mm must be > 0"),
    (dict(name="waves", pixel_mm=0.7), "must be > 0 and divide the board's length (300 mm)"),
    (dict(name="waves", depth_mm=45.0), "on a 40 mm board it may be at most 38 mm deep"),
])
def test_bad_pattern_options_are_refused(kwargs, message):
    with pytest.raises(TargetError) as error:
        pattern(**kwargs)
    assert message in str(error.value)


@pytest.mark.parametrize("depth, message", [
    (np.array([[0.0, np.nan]]), "depth at pixel [0, 1] (x 1.5 mm, y 0.5 mm) is nan; every depth must be a finite number"),
    (np.array([[0.0, -0.5]]), "depth at pixel [0, 1] is -0.5 mm; removal depth must be >= 0 mm"),
    (np.array([[50.0, 0.0]]), "the target is 50 mm deep at pixel [0, 0]; on a 40 mm board it may be at most 38 mm deep"),
    (np.zeros((0, 2)), "a heightfield needs a non-empty 2-D array"),
])
def test_bad_heightfields_are_refused(depth, message):
    with pytest.raises(TargetError) as error:
        Heightfield(depth, 1.0, Board(max(depth.shape[1], 1), max(depth.shape[0], 1), 40))
    assert message in str(error.value)


@pytest.mark.parametrize("pixel", [0.0, -1.0, float("nan")])
def test_a_zero_or_negative_pixel_size_is_refused(pixel):
    with pytest.raises(TargetError, match="pixel size is .*; it must be a finite number from 0.01 to 50 mm"):
        Heightfield(np.zeros((2, 2)), pixel, Board(2, 2, 40))


def test_the_grid_must_match_the_board():
    with pytest.raises(TargetError, match="board length is 30 mm but the grid has 2 pixels of 1 mm = 2 mm"):
        Heightfield(np.zeros((2, 2)), 1.0, Board(30, 2, 40))


def test_pixel_layout_follows_contract_3():
    depth = np.zeros((4, 6))
    depth[1, 4] = 2.0          # row 1 covers y in [1, 2), column 4 covers x in [4, 5)
    hf = Heightfield(depth, 1.0, Board(6, 4, 40))
    assert hf.depth_at(4.5, 1.5) == 2.0 and hf.depth_at(1.5, 4.5) == 0.0
    assert np.allclose(hf.x_mm, np.arange(6) + 0.5) and np.allclose(hf.y_mm, np.arange(4) + 0.5)
    assert hf.depth_at(-1.0, 0.5) == 0.0


def test_boards_refuse_impossible_sizes_and_fold_the_grain():
    with pytest.raises(TargetError, match="board thickness_mm is 0; it must be a finite number > 2 and <= 1000 mm"):
        Board(300, 200, 0)
    # No board a plan could not be read back with (a PNG's text fields once made a 5000 mm thick one).
    with pytest.raises(TargetError, match="board thickness_mm is 5000; it must be a finite number > 2 and <= 1000 mm"):
        Board(300, 200, 5000)
    with pytest.raises(TargetError, match=r"board grain_direction_deg is 1e\+300; it must be a finite angle within one"):
        Board(grain_direction_deg=1e300)
    assert Board(grain_direction_deg=-90.0).grain_direction_deg == 270.0
    assert float(Board(grain_direction_deg=30.0).grain_angle_deg(210.0)) == 180.0


def test_surface_metrics_against_hand_computed_values():
    board = Board(4, 1, 10)
    target = Heightfield(np.array([[1.0, 1.0, 0.0, 0.0]]), 1.0, board)
    carved = target.with_depth(np.array([[1.5, 0.0, 0.0, 0.25]]))
    err = surface_error(carved, target)
    assert err.max_overcut_mm == 0.5 and err.max_undercut_mm == 1.0
    assert err.mae_mm == pytest.approx((0.5 + 1.0 + 0.25) / 4)
    assert err.rmse_mm == pytest.approx(np.sqrt((0.25 + 1.0 + 0.0625) / 4))
    assert err.removed_volume_mm3 == 1.75 and err.target_volume_mm3 == 2.0
    assert err.coverage == 0.5          # of the two pixels that need removal, one was reached
    assert surface_error(target, target).rmse_mm == 0.0


def test_metrics_need_one_grid():
    a = Heightfield(np.zeros((2, 2)), 1.0, Board(2, 2, 10))
    b = Heightfield(np.zeros((4, 4)), 0.5, Board(2, 2, 10))
    with pytest.raises(TargetError, match="must share one grid"):
        surface_error(a, b)


def test_a_board_is_of_a_species_the_workshop_knows():
    from nets.workshop.species import SPECIES
    from targets.board import SPECIES_NAMES

    assert set(SPECIES_NAMES) == set(SPECIES)
    for name in ("unobtainium", "lime\nMoveJ", "", None):
        with pytest.raises(TargetError, match="board species is .*; it must be one of lime, oak, pine"):
            Board(species=name)


@pytest.mark.parametrize("fields, named", [
    (("300", 200, 40), "length_mm is '300', a str"), ((300, None, 40), "width_mm is None, a NoneType"),
    ((300 + 0j, 200, 40), "length_mm is (300+0j), a complex"), ((True, 200, 40), "length_mm is True, a bool"),
    ((np.array([300.0, 301.0]), 200, 40), "length_mm is array([300., 301.]), a ndarray"),
    ((300, 200, 40, "90"), "grain_direction_deg is '90', a str")])
def test_board_numbers_must_be_real_numbers(fields, named):
    """Probe 10, T1 and S2 (issue 14): a str, None, complex, bool or array refused by name, not numpy's TypeError."""
    with pytest.raises(TargetError, match="^board " + re.escape(named) + "; it must be a finite "):
        Board(*fields)


@pytest.mark.parametrize("call, message", [
    (lambda: Heightfield(np.zeros((10, 20)), 2.0, None),
     "heightfield board is None, a NoneType; it must be a targets.board.Board"),
    (lambda: Heightfield(np.zeros((10, 20)), 2.0, {"length_mm": 40}),
     "heightfield board is {'length_mm': 40}, a dict; it must be a targets.board.Board"),
    (lambda: load_target("pattern:rosette", pixel_mm=4, board={"length_mm": 300}),
     "board is {'length_mm': 300}, a dict; it must be a targets.board.Board or None"),
    (lambda: save_target(np.zeros((3, 3)), "never-written.npy"),
     "the target to save is array([[0., 0., 0.], [0., 0., 0.], [0..., a ndarray; it must be a targets.heightfield.Heightfield")])
def test_object_parameters_must_be_of_their_type(call, message):
    """Probe 10, T2 (issue 14): an AttributeError ('no attribute thickness_mm') came out of these."""
    with pytest.raises(TargetError) as refused:
        call()
    assert str(refused.value) == message


@pytest.mark.parametrize("depth, message", [
    ([[0.0] * 20, [0.0] * 19], "heightfield depth_mm is ragged (its rows are not all as long); it must be a "
                               "non-empty 2-D array of numbers (mm)")])
def test_heightfield_depths_must_be_an_array_of_numbers(depth, message):
    """Probe 10, T3 (issue 14): numpy's 'inhomogeneous shape' error came out of a ragged list."""
    with pytest.raises(TargetError) as refused:
        Heightfield(depth, 2.0, Board(40, 4, 40))
    assert str(refused.value) == message


def test_depth_at_refuses_points_that_are_not_numbers():
    """Probe 10, T3 (issue 14): depth_at('a', 'b') let numpy's ValueError out."""
    with pytest.raises(TargetError, match=r"^depth_at x_mm is 'a', a str; it must be a number or an array of "):
        Heightfield.flat(Board(40, 20, 40), 2.0).depth_at("a", "b")


@pytest.mark.parametrize("depth, message", [
    (np.ones((2, 20), bool), "heightfield depth_mm holds an array of dtype bool; it must be a non-empty 2-D array of "
                             "numbers (mm)"),
    (np.zeros((2, 20), complex) + 1j, "heightfield depth_mm holds an array of dtype complex128; it must be a non-empty "
                                      "2-D array of numbers (mm)"),
    (np.full((2, 20), "1"), "heightfield depth_mm holds an array of dtype <U1; it must be a non-empty 2-D array of "
                            "numbers (mm)"),
    (np.ma.masked_array(np.zeros((2, 20)), mask=np.eye(2, 20, dtype=bool)),
     "heightfield depth_mm is a masked array, whose mask would be dropped; it must be a non-empty 2-D array of "
     "numbers (mm), the masked cells filled")])
def test_heightfield_depths_are_held_to_the_npy_readers_dtype_rule(depth, message):
    """Probe 10, S1 (issue 14): bool, complex, str and masked arrays were taken as depths (True as 1 mm, the
    imaginary part and the mask dropped), though targets.io.npy refuses them."""
    with pytest.raises(TargetError) as refused:
        Heightfield(depth, 2.0, Board(40, 4, 40))
    assert str(refused.value) == message


def test_depth_at_refuses_points_that_are_not_finite():
    """Probe 10, S1 (issue 14): depth_at(nan, nan) gave 0.0, a NaN point taken as off the board."""
    with pytest.raises(TargetError, match=r"^depth_at x_mm is nan at index 0; every point must be finite \(mm\)$"):
        Heightfield.flat(Board(40, 20, 40), 2.0).depth_at(float("nan"), float("nan"))


def test_numpy_integers_are_taken_where_numpy_floats_are():
    """Probe 10, M1 (issue 14): a pixel size of np.int64(2) was refused as 'not a finite number from 0.01 to 50 mm'."""
    board = Board(40, 20, 40)
    assert Heightfield(np.zeros((10, 20)), np.int64(2), board).pixel_mm == 2.0
    assert load_target("pattern:flutes", pixel_mm=np.int64(4)).pixel_mm == 4.0
    flat = Heightfield.flat(board, 2.0)
    assert surface_error(flat, flat, region_tolerance_mm=np.int64(1), band_mm=np.int64(1)).rmse_mm == 0.0


def test_a_board_no_thicker_than_the_floor_is_refused_where_it_is_made():
    """Probe 10, S3 (issue 14): Board(300, 200, 1.0) was taken, and refused only where a heightfield was made
    ('may be at most -1 mm deep')."""
    with pytest.raises(TargetError, match=r"^board thickness_mm is 1.0; it must be a finite number > 2 and <= 1000 mm "
                                          r"\(a cut leaves 2 mm of board under it\)$"):
        Board(300, 200, 1.0)


@pytest.mark.parametrize("make, message", [
    (lambda: LayoutSettings(max_cut_mm="2.5"), "layout max_cut_mm is '2.5', a str; it must be a finite number > 0"),
    (lambda: LayoutSettings(form_margin_share=None),
     "layout form_margin_share is None, a NoneType; it must be >= 0 and < 1"),
    (lambda: LayoutSettings(max_passes=2.5), "layout max_passes is 2.5, a float; it must be a whole number >= 1"),
    (lambda: Stroke("a", [0, 1], 1, 1), "stroke x_mm is 'a', a str; it must be a number or an array of numbers (mm)")])
def test_layout_and_stroke_numbers_must_be_numbers(make, message):
    """Probe 10, T1 (issue 14), the other dataclasses of targets/ that take numbers: numpy's TypeError or
    ValueError came out of these."""
    with pytest.raises(TargetError) as refused:
        make()
    assert str(refused.value) == message
