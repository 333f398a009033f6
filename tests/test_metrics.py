"""Surface figures over the target region, against hand-computed values (the board-wide figures
are checked in test_targets_core.py)."""

import numpy as np
import pytest

from targets.board import Board
from targets.errors import TargetError
from targets.heightfield import Heightfield
from targets.metrics import REGION_TOLERANCE_MM, WITHIN_MM, region_rmse_mm, surface_error

BOARD_FIELDS = {"rmse_mm", "mae_mm", "max_overcut_mm", "max_undercut_mm", "removed_volume_mm3", "target_volume_mm3",
                "coverage"}


@pytest.fixture
def row():
    """Five 2 mm pixels: the first is shallower than the region tolerance, the last untouched."""
    target = Heightfield(np.array([[0.05, 1.0, 2.0, 3.0, 0.0]]), 2.0, Board(10, 2, 10))
    return target, target.with_depth(np.array([[1.05, 1.2, 1.0, 3.8, 0.0]]))


def test_region_figures_against_hand_computed_values(row):
    target, carved = row
    err = surface_error(carved, target)
    # Inside the region (pixels 1 to 3) carved - target is 0.2, -1.0 and 0.8 mm.
    assert err.region_pixels == 3 and err.region_area_mm2 == 3 * 2.0**2
    assert err.region_rmse_mm == pytest.approx(np.sqrt((0.04 + 1.0 + 0.64) / 3), abs=1e-12)
    assert err.region_mae_mm == pytest.approx(2.0 / 3, abs=1e-12)
    assert (err.region_within_fraction, err.region_short_fraction, err.region_over_fraction) == pytest.approx(
        (1 / 3, 1 / 3, 1 / 3), abs=1e-12)
    assert err.region_max_overcut_mm == pytest.approx(0.8, abs=1e-12)
    assert (err.region_tolerance_mm, err.band_mm) == (REGION_TOLERANCE_MM, WITHIN_MM) == (0.1, 0.5)
    # The board-wide figures still count every pixel, the 1 mm overcut outside the region too.
    assert err.max_overcut_mm == pytest.approx(1.0, abs=1e-12)
    assert err.rmse_mm == pytest.approx(np.sqrt((1.0 + 0.04 + 1.0 + 0.64 + 0.0) / 5), abs=1e-12)


def test_region_follows_its_settings(row):
    target, carved = row
    err = surface_error(carved, target, region_tolerance_mm=1.5, band_mm=1.0)
    # Pixels 2 and 3 only (carved - target -1.0 and 0.8): both within the 1 mm band, its edge included.
    assert err.region_pixels == 2
    assert err.region_rmse_mm == pytest.approx(np.sqrt((1.0 + 0.64) / 2), abs=1e-12)
    assert (err.region_within_fraction, err.region_short_fraction, err.region_over_fraction) == (1.0, 0.0, 0.0)
    assert (err.region_tolerance_mm, err.band_mm) == (1.5, 1.0)


def test_the_band_edges_count_as_within():
    target = Heightfield(np.array([[1.0, 1.0]]), 1.0, Board(2, 1, 10))
    err = surface_error(target.with_depth(np.array([[1.5, 0.5]])), target)
    assert (err.region_within_fraction, err.region_short_fraction, err.region_over_fraction) == (1.0, 0.0, 0.0)


def test_an_empty_region_has_no_error():
    target = Heightfield(np.zeros((2, 3)), 1.0, Board(3, 2, 10))
    err = surface_error(target.with_depth(np.full((2, 3), 0.7)), target)
    assert err.region_pixels == 0 and err.region_area_mm2 == 0.0
    assert (err.region_rmse_mm, err.region_mae_mm, err.region_max_overcut_mm) == (0.0, 0.0, 0.0)
    assert (err.region_within_fraction, err.region_short_fraction, err.region_over_fraction) == (1.0, 0.0, 0.0)
    assert err.rmse_mm == pytest.approx(0.7)


def test_shares_of_the_region_add_up_to_one():
    rng = np.random.default_rng(13)
    for case in range(20):
        target = Heightfield(rng.uniform(0, 3, (6, 7)) * (rng.random((6, 7)) < 0.6), 1.0, Board(7, 6, 10))
        carved = target.with_depth(np.clip(target.depth_mm + rng.normal(0, 0.6, target.shape), 0, None))
        err = surface_error(carved, target)
        total = err.region_within_fraction + err.region_short_fraction + err.region_over_fraction
        assert total == pytest.approx(1.0, abs=1e-12), f"case {case} of default_rng(13)"
        assert err.region_pixels == int((target.depth_mm > 0.1).sum())


def test_every_board_wide_field_is_kept(row):
    target, carved = row
    fields = surface_error(carved, target).to_dict()
    assert BOARD_FIELDS < set(fields)
    assert isinstance(fields["region_pixels"], int) and all(type(v) in (int, float) for v in fields.values())


@pytest.mark.parametrize("setting, value", [("region_tolerance_mm", -0.1), ("band_mm", float("nan")),
                                            ("band_mm", True)])
def test_bad_settings_are_refused_by_name(row, setting, value):
    with pytest.raises(TargetError, match=f"{setting} is {value!r}(, a bool)?; it must be a finite number >= 0 mm"):
        surface_error(*row, **{setting: value})


def test_region_rmse_between_two_surfaces(row):
    target, carved = row
    # Over pixels 1 to 3: the carved surface against the target itself is the region RMSE.
    assert region_rmse_mm(carved, target, target) == pytest.approx(surface_error(carved, target).region_rmse_mm)
    assert region_rmse_mm(carved, carved, target) == 0.0
    with pytest.raises(TargetError, match="must share one grid"):
        region_rmse_mm(carved, Heightfield(np.zeros((2, 10)), 1.0, Board(10, 2, 10)), target)
