"""The tenth probe's leftovers in the Python API (issue 14): values in the wrong unit, or no value at all,
taken without a word. Each case is the probe's input; the shipped defaults still pass."""

import pytest

from robot_model import GougeTool
from robot_model.errors import RobotModelError
from robot_model.gouge import Gouge


def test_a_tcp_offset_in_metres_is_refused_naming_the_gouges_width():
    """S3: GougeTool(tcp_offset_mm=(0, 0, 0.21)), 210 mm in metres, was a 0.21 mm TCP."""
    with pytest.raises(RobotModelError) as error:
        GougeTool(tcp_offset_mm=(0, 0, 0.21))
    assert str(error.value) == (
        "tool tcp_offset_mm is (0.0, 0.0, 0.21), 0.21 mm from the flange; it must be at least 20 mm from it, the "
        "width of its gouge 'gouge-9-20': with less blade out of the holder than the edge is wide, the holder would "
        "enter the groove the edge cuts (an offset in metres?)")


def test_the_tcp_floor_follows_the_gouge_and_passes_the_default_tool():
    assert GougeTool().tcp_offset_mm == (0.0, 0.0, 210.0)
    narrow = Gouge.sweep9(6.0)
    assert GougeTool(gouge=narrow, tcp_offset_mm=(0.0, 0.0, 6.0)).gouge is narrow
    with pytest.raises(RobotModelError, match="at least 6 mm from it"):
        GougeTool(gouge=narrow, tcp_offset_mm=(3.0, 0.0, 5.0))
