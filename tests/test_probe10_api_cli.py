"""The tenth probe's remarks on carve reconstruct and carve batch (issue 14): a cause named as another,
and an address that could never work waited on for 30 s."""

import pytest

from planner.api import load_bundle
from planner.errors import PlannerError
from planner.reconstruct import reconstruct
from targets.io import load_target


def test_reconstruct_at_a_coarse_pixel_names_the_pixel_as_the_cause():
    """M4: pattern:flutes at 4 mm pixels was told 'nothing ... shaped like a gouge groove'; at 1 mm it gives 6."""
    with pytest.raises(PlannerError) as error:
        reconstruct(load_target("pattern:flutes", pixel_mm=4.0), load_bundle())
    assert str(error.value) == (
        "no grooves found to reconstruct: the pixel size (--pixel-mm) is 4 mm, coarser than the 1 mm the groove "
        "test smooths the depth by, so a groove's curvature across it is not resolved (nothing on the board is "
        "deeper than 0.2 mm and shaped like a gouge groove (the deepest point is 3.00 mm)): give a pixel size of "
        "1 mm or less")


def test_reconstruct_of_a_flat_board_at_a_coarse_pixel_does_not_blame_the_pixel():
    flat = load_target("pattern:flutes", pixel_mm=4.0)
    flat = flat.with_depth(flat.depth_mm * 0.0)
    with pytest.raises(PlannerError) as error:
        reconstruct(flat, load_bundle())
    assert "pixel" not in str(error.value) and "the deepest point is 0.00 mm" in str(error.value)
