"""The gouge's chip geometry against independent computations."""

import re

import numpy as np
import pytest

from robot_model.errors import RobotModelError
from robot_model.gouge import DEFAULT_GOUGE, Gouge
from robot_model.tolerances import TOLERANCES


def _segment_by_quadrature(radius, depth, n=200_001):
    """Area of the circular segment of height ``depth`` by summing thin horizontal strips."""
    z = np.linspace(radius - depth, radius, n)          # height above the circle's centre
    half_chord = np.sqrt(np.maximum(radius**2 - z**2, 0.0))
    return np.trapezoid(2.0 * half_chord, z)


@pytest.mark.parametrize("depth", [0.1, 1.0, 2.5, 5.0, 9.9])
def test_section_area_equals_the_circular_segment(depth):
    assert DEFAULT_GOUGE.section_area_mm2(depth) == pytest.approx(_segment_by_quadrature(10.0, depth), rel=1e-6)


@pytest.mark.parametrize("depth", [0.1, 1.0, 2.5, 5.0, 9.9])
def test_width_is_the_chord_at_the_surface(depth):
    # Pythagoras on the chord at height (R - d) above the arc's lowest point.
    expected = 2.0 * np.sqrt(10.0**2 - (10.0 - depth) ** 2)
    assert abs(DEFAULT_GOUGE.width_at_depth(depth) - expected) < TOLERANCES.geometry_mm * 1e3


def test_half_disc_at_full_depth_and_buried_beyond():
    g = DEFAULT_GOUGE
    assert g.wing_depth_mm == pytest.approx(10.0)
    assert g.section_area_mm2(10.0) == pytest.approx(np.pi * 100.0 / 2.0)
    assert g.engaged_edge_mm(10.0) == pytest.approx(np.pi * 10.0)
    assert g.width_at_depth(12.0) == pytest.approx(20.0)
    assert g.section_area_mm2(12.0) == pytest.approx(np.pi * 50.0 + 20.0 * 2.0)


def test_flatter_sweep_buries_its_wings_sooner():
    flat = Gouge(name="gouge-flat-20", width_mm=20.0, radius_mm=20.0)
    assert flat.wing_depth_mm == pytest.approx(20.0 - np.sqrt(300.0))
    assert flat.width_at_depth(flat.wing_depth_mm + 0.5) == pytest.approx(20.0)


def test_geometry_is_monotone_and_vectorised():
    depth = np.linspace(0.0, 12.0, 500)
    for quantity in (DEFAULT_GOUGE.width_at_depth, DEFAULT_GOUGE.section_area_mm2, DEFAULT_GOUGE.engaged_edge_mm):
        values = quantity(depth)
        assert values.shape == depth.shape
        assert np.all(np.diff(values) >= -1e-12)
    assert DEFAULT_GOUGE.section_area_mm2(-1.0) == 0.0


def test_sweep9_scales_the_force_limit_with_width_squared():
    small = Gouge.sweep9(10.0)
    assert small.radius_mm == 5.0 and small.name == "gouge-9-10"
    assert small.force_limit_n == pytest.approx(DEFAULT_GOUGE.force_limit_n / 4.0)


@pytest.mark.parametrize("fields, message", [
    (dict(width_mm=0.0), "width_mm is 0.0; it must be >= 1 mm"),
    (dict(radius_mm=5.0), "radius_mm is 5.0; it must be >= width_mm / 2 = 10.0 mm"),
    (dict(bevel_deg=60.0), "bevel_deg is 60.0; it must be in [5, 45] degrees"),
    (dict(force_limit_n=float("nan")), "force_limit_n is nan"),
])
def test_impossible_gouges_are_refused(fields, message):
    with pytest.raises(RobotModelError, match=message.replace("[", r"\[").replace("]", r"\]")):
        Gouge(**fields)


@pytest.mark.parametrize("field, value, shown", [("width_mm", "20", "'20', a str"), ("width_mm", True, "True, a bool"),
                                                 ("radius_mm", None, "None, a NoneType"),
                                                 ("bevel_deg", 20j, "20j, a complex"),
                                                 ("force_limit_n", np.array([1.0, 2.0]), "array([1., 2.]), a ndarray")])
def test_gouge_numbers_must_be_real_numbers(field, value, shown):
    """Probe 10, T1 and S2 (issue 14): numpy's TypeError came out of Gouge(width_mm='20'); True was a 1 mm gouge."""
    with pytest.raises(RobotModelError, match=f"^gouge {field} is {re.escape(shown)}; it must be "):
        Gouge(**{field: value, **({"radius_mm": 10.0} if field == "width_mm" else {})})


@pytest.mark.parametrize("name, message", [
    ("gouge-9-30", "gouge name is 'gouge-9-30', a gouge 30 mm wide of radius 15 mm, but its width_mm is 20.0 and "
                   "radius_mm 10.0; a gouge's name must state its size (or name it otherwise)"),
    (None, "gouge name is None, a NoneType; it must be a str, e.g. 'gouge-9-20'")])
def test_gouge_names_are_held_to_the_plan_readers_rule(name, message):
    """Probe 10, S4 (issue 14): Gouge(name='gouge-9-30') 20 mm wide was taken, though carve evaluate refuses that
    tool in a plan; a name of None too."""
    with pytest.raises(RobotModelError) as refused:
        Gouge(name=name)
    assert str(refused.value) == message


def test_a_gouge_narrower_than_1_mm_is_refused_as_a_unit_mix_up():
    """Probe 10, S3 (issue 14): Gouge(width_mm=0.02, radius_mm=0.01), a 20 mm gouge in metres, was taken."""
    with pytest.raises(RobotModelError, match=r"^gouge width_mm is 0.02; it must be >= 1 mm, as wide as the "
                                              r"narrowest carving gouge \(a width in metres\?\)$"):
        Gouge(name="g", width_mm=0.02, radius_mm=0.01)
