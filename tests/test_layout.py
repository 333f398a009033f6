"""The stroke layout: passes, directions with respect to the grain, frames, and coverage."""

import numpy as np
import pytest

from targets.board import Board
from targets.heightfield import Heightfield
from targets.layout import LayoutSettings, lay_out
from targets.metrics import surface_error
from targets.patterns import PATTERNS, pattern


@pytest.fixture(scope="module")
def layouts():
    return {name: lay_out(pattern(name, pixel_mm=1.0)) for name in PATTERNS}


@pytest.mark.parametrize("name", sorted(PATTERNS))
def test_every_pattern_is_covered(layouts, name):
    layout = layouts[name]
    assert layout.strokes
    assert not layout.uncovered.any()
    assert surface_error(layout.carved, layout.target).coverage > 0.9


@pytest.mark.parametrize("name", sorted(PATTERNS))
def test_no_stroke_is_cut_against_the_grain(layouts, name):
    for stroke in layouts[name].strokes:
        assert np.all(stroke.grain_angles_deg <= 90.0 + 1e-9)
        assert stroke.grain_angles_deg == pytest.approx(layouts[name].target.board.grain_angle_deg(stroke.headings_deg))


def test_grooves_along_the_grain_are_cut_with_it_one_stroke_each(layouts):
    strokes = layouts["flutes"].strokes
    assert len(strokes) == 6 and {s.heading_deg for s in strokes} == {0.0}
    assert surface_error(layouts["flutes"].carved, layouts["flutes"].target).rmse_mm < 0.05


def test_grooves_across_the_grain_are_cut_across_it():
    flutes = pattern("flutes", pixel_mm=1.0, board=Board(200, 300, 40))
    # The same flutes on a board whose grain runs across them: strokes along the grain would be
    # a flute's width long, so the flutes are cut along their length, across the grain.
    crossed = Heightfield(flutes.depth_mm, 1.0, Board(200, 300, 40, grain_direction_deg=90.0))
    layout = lay_out(crossed)
    first = layout.passes[0].strokes
    assert len(first) == 9 and {round(float(g)) for s in first for g in s.grain_angles_deg} == {90}
    long = [s for s in layout.strokes if s.target_length_mm >= LayoutSettings().min_stroke_mm]
    assert {round(float(g)) for s in long for g in s.grain_angles_deg} == {90}


def test_frames_carry_spacing_depth_width_and_limit(layouts):
    settings = LayoutSettings()
    for stroke in layouts["waves"].strokes:
        assert np.allclose(np.diff(stroke.s_mm), settings.frame_spacing_mm)
        assert stroke.s_mm[0] == pytest.approx(settings.frame_spacing_mm / 2)
        assert stroke.target_length_mm == pytest.approx(len(stroke.s_mm) * settings.frame_spacing_mm)
        assert np.all(stroke.depth_mm <= stroke.limit_depth_mm + settings.sparse_overcut_mm + 1e-9)
        assert np.allclose(stroke.width_mm, 2 * np.sqrt(np.maximum(20 * stroke.depth_mm - stroke.depth_mm**2, 0)))
        step = np.hypot(np.diff(stroke.x_mm), np.diff(stroke.y_mm))
        assert np.allclose(step, settings.frame_spacing_mm)


def test_passes_take_layers_no_deeper_than_a_cut_may(layouts):
    settings = LayoutSettings()
    deep = lay_out(pattern("waves", pixel_mm=1.0, depth_mm=6.0))
    assert len(deep.passes) >= 3
    first = deep.passes[0]
    # The first pass asks for no more than the layer plus what the round section adds at a band's
    # edge: half a stepover, and a pixel for where the band's last pixel centre may lie.
    stepover = settings.stepover_ratio * 2 * np.sqrt(20 * 2.5 - 2.5**2)
    sag = 10.0 - np.sqrt(100.0 - (0.5 * stepover + 1.0) ** 2)
    assert max(s.cut_depth_mm.max() for s in first.strokes) <= settings.max_cut_mm + sag + 1e-6


def test_stroke_names_follow_the_plan_contract(layouts):
    names = [s.name for s in layouts["rosette"].strokes]
    assert len(set(names)) == len(names)
    assert names[0] == "p0-c0001"
    assert all(n.startswith(f"p{s.pass_index}-c") for n, s in zip(names, layouts["rosette"].strokes))


def test_an_uncarved_target_needs_no_strokes():
    flat = Heightfield.flat(Board(50, 40, 40), 1.0)
    layout = lay_out(flat)
    assert layout.passes == () and not layout.uncovered.any()
