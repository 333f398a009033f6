"""Roughing and finishing passes, the shortest cut, and the guard against geometry (issue 13)."""

import math

import numpy as np
import pytest

from nets.default_bundle import load_default_bundle
from planner.errors import PlannerError
from planner.guard import nets_carving
from planner.passes import FINISHING, ROUGHING, PassSettings, finish_allowance_mm, finishing_stepover_mm, schedule
from planner.panel import PanelSettings, plan_panel
from planner.stroke.costs import CycleTime, Smoothness, Tracking
from planner.strategies import shallowest_trusted_cut_mm
from robot_model.gouge import DEFAULT_GOUGE
from targets.board import Board
from targets.carving import Stroke, carve
from targets.heightfield import Heightfield
from targets.layout import LayoutSettings

SMALL = Board(120, 60, 40)


@pytest.fixture(scope="module")
def bundle():
    return load_default_bundle()


def pocket(depth_mm: float, pixel_mm: float = 1.0, board: Board = SMALL, ramp_mm: float = 10.0) -> Heightfield:
    """A flat-floored pocket along the grain, its walls the gouge's own section, its ends ramped."""
    flat = Heightfield.flat(board, pixel_mm)
    x = np.linspace(15.0, board.length_mm - 15.0, 41)
    ramp = np.clip(np.minimum(x - x[0], x[-1] - x) / ramp_mm, 0.0, 1.0) * depth_mm
    strokes = [Stroke.of_gouge(x, np.full_like(x, y), ramp, DEFAULT_GOUGE) for y in (24.0, 30.0, 36.0)]
    return carve(flat, strokes)


def test_roughing_layers_are_even_and_leave_the_allowance():
    target = pocket(6.0)
    settings = PassSettings(finish_allowance_mm=0.8)
    passes = schedule(target, LayoutSettings(max_cut_mm=2.5), settings, DEFAULT_GOUGE, shallowest_trusted_mm=0.5)
    kinds = [p.kind for p in passes]
    rough = [p for p in passes if p.kind == ROUGHING]
    assert kinds == [ROUGHING] * 3 + [FINISHING] * 2   # about 6 - 0.8 = 5.2 mm in three layers of 1.73 mm
    assert all(math.isclose(p.layout.max_cut_mm, (target.max_depth_mm - 0.8) / 3) for p in rough)
    np.testing.assert_allclose(rough[0].aim.depth_mm, np.maximum(target.depth_mm - 0.8, 0.0))
    assert passes[-1].aim is target
    # the stepover of the roughing passes stays that of the layout, whatever their layer
    chord = lambda d: float(DEFAULT_GOUGE.width_at_depth(d))
    assert math.isclose(rough[0].layout.stepover_ratio * chord(rough[0].layout.max_cut_mm),
                        LayoutSettings().stepover_ratio * chord(2.5))


def test_the_allowance_stays_over_the_shallowest_trusted_cut():
    settings = PassSettings(finish_allowance_mm=0.3, trusted_margin_mm=0.2)
    assert finish_allowance_mm(settings, 0.52) == pytest.approx(0.72)
    assert finish_allowance_mm(settings, 0.0) == pytest.approx(0.3)
    shallow = pocket(0.6)   # shallower than the allowance: the finishing pass alone carves it
    passes = schedule(shallow, LayoutSettings(), PassSettings(), DEFAULT_GOUGE, shallowest_trusted_mm=0.52)
    assert {p.kind for p in passes} == {FINISHING}


def test_finishing_stepover_leaves_the_scallop_it_is_sized_for():
    """Oracle: two ideal grooves of the finishing stepover, carved on a fine grid, leave a ridge of
    the scallop height between them."""
    scallop = 0.15
    step = finishing_stepover_mm(DEFAULT_GOUGE, scallop, 100.0)
    board = Board(60, 40, 40)
    x = np.array([10.0, 50.0])
    grooves = [Stroke.of_gouge(x, np.full(2, 20.0 + side * step / 2), np.full(2, 3.0), DEFAULT_GOUGE)
               for side in (-1, 1)]
    carved = carve(Heightfield.flat(board, 0.05), grooves)
    row = carved.depth_mm[:, int(30.0 / 0.05)]
    y = (np.arange(row.size) + 0.5) * 0.05
    between = (y > 20.0 - step / 2) & (y < 20.0 + step / 2)
    assert 3.0 - row[between].min() == pytest.approx(scallop, abs=0.01)
    assert finishing_stepover_mm(DEFAULT_GOUGE, scallop, 2.0) == 2.0   # never wider than the roughing stepover


@pytest.mark.parametrize("field, value", [("finish_allowance_mm", 0.0), ("finish_scallop_mm", float("nan")),
                                          ("min_cut_mm", -5.0), ("min_cut_mm", True)])
def test_bad_pass_settings_are_refused_by_name(field, value):
    with pytest.raises(PlannerError, match=field):
        PassSettings(**{field: value})


@pytest.fixture(scope="module")
def deep_plan(bundle):
    target = pocket(4.0, pixel_mm=2.0)
    return target, plan_panel(target, "learned", bundle, PanelSettings(workers=1, progress=False))


def test_a_deep_target_is_roughed_then_finished(deep_plan, bundle):
    target, result = deep_plan
    plan = result.plan
    allowance = finish_allowance_mm(PassSettings(), shallowest_trusted_cut_mm(bundle))
    passes = sorted(plan.passes())
    assert len(passes) >= 2
    first = [c for c in plan.cuts if c.pass_index == passes[0]]
    later = [c for c in plan.cuts if c.pass_index != passes[0]]
    assert first and later
    # roughing frames are predicted to carve no deeper than the target less the allowance (the
    # commanded edge may go deeper: the nets know a cut comes out shallower than commanded)
    for cut in first:
        for f in cut.frames:
            floor = float(target.depth_at(np.array([f["x_mm"]]), np.array([f["y_mm"]]))[0])
            assert f["predicted"]["depth_mm"] + f["surface_mm"] <= floor - allowance + 0.45
    # the finishing passes take the surface to the target in the plan's own belief
    region = target.depth_mm > 0.1
    error = result.predicted.depth_mm - target.depth_mm
    assert np.sqrt(np.mean(error[region] ** 2)) < 0.35


def test_no_cut_is_shorter_than_the_shortest_a_gouge_takes(deep_plan):
    _, result = deep_plan
    spacing = LayoutSettings().frame_spacing_mm
    assert all(len(c.frames) * spacing >= PassSettings().min_cut_mm - 1e-9 for c in result.plan.cuts)


def test_short_strokes_are_left_out_and_noted(bundle):
    flat = Heightfield.flat(SMALL, 1.0)
    x = np.array([50.0, 56.0])   # a 6 mm scoop: shorter than the 15 mm shortest cut
    target = carve(flat, [Stroke.of_gouge(x, np.full(2, 30.0), np.full(2, 1.5), DEFAULT_GOUGE)])
    plan = plan_panel(target, "boolean", None, PanelSettings(workers=1, progress=False)).plan
    assert all(len(c.frames) * 5.0 >= 15.0 for c in plan.cuts)
    assert any("shorter than the 15 mm" in n["reason"] for n in plan.notes)


def test_the_guard_returns_geometry_when_the_learned_strokes_are_believed_worse(bundle):
    """A planted case: strokes whose cost rewards missing the target (a negative tracking weight)
    carve far from it in the nets' belief; the guard must not return them while a geometric plan
    is believed better and safe."""
    target = pocket(2.0, pixel_mm=2.0, ramp_mm=1.0)   # steep ends: the geometric plans stay inside the domain
    hurried = PanelSettings(workers=1, progress=False, stroke_costs=(Tracking(weight=-1.0), Smoothness(), CycleTime()))
    unguarded = plan_panel(target, "learned", bundle, PanelSettings(**{**hurried.__dict__, "guard": False})).plan
    guarded = plan_panel(target, "learned", bundle, hurried).plan
    baselines = {name: nets_carving(plan_panel(target, name, bundle, hurried).plan, target, bundle)
                 for name in ("boolean", "constant")}
    planted = nets_carving(unguarded, target, bundle).region_rmse_mm(target)
    eligible = [b for b in baselines.values() if b.unsafe_frames == 0 and b.outside_domain_frames == 0]
    assert eligible, [(b.unsafe_frames, b.outside_domain_frames) for b in baselines.values()]
    best = min(eligible, key=lambda b: b.region_rmse_mm(target))
    assert planted > best.region_rmse_mm(target)       # the plant holds: unguarded, learned is believed worse
    returned = nets_carving(guarded, target, bundle)
    assert returned.region_rmse_mm(target) <= best.region_rmse_mm(target) + 1e-9
    assert returned.unsafe_frames == 0 and returned.outside_domain_frames == 0
    assert guarded.planner == "learned" and any(n["action"] == "fallback" for n in guarded.notes)
    assert all("p_success" in f["predicted"] for c in guarded.cuts for f in c.frames)


def test_the_guard_keeps_a_learned_plan_believed_no_worse(deep_plan):
    _, result = deep_plan
    assert any(n["action"] in ("checked", "fallback") for n in result.plan.notes)


@pytest.mark.parametrize("option, value", [("--min-cut-mm", "-3"), ("--finish-allowance-mm", "nan"),
                                           ("--finish-scallop-mm", "x")])
def test_carve_plan_refuses_bad_pass_options_by_name(option, value, tmp_path):
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "planner.cli", "plan", "--target", "pattern:flutes", "--planner",
                           "boolean", "--out", str(tmp_path / "plan.json"), option, value],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode != 0 and option in done.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "plan.json").exists()


def test_the_guard_says_why_a_geometric_plan_believed_better_is_not_taken():
    """Planted: the Boolean plan is believed more accurate but has frames the nets call unsafe; the learned plan
    is kept, and the note says which frames kept the other out (it read as preferring a worse plan)."""
    from planner.guard import NetsCarving, choose

    target = pocket(2.0)
    learned = NetsCarving(target.with_depth(0.5 * target.depth_mm), {}, 0, 0)
    boolean = NetsCarving(target, {}, 3, 2)
    name, note = choose({"learned": learned, "boolean": boolean}, target)
    assert name == "learned" and note["action"] == "checked"
    assert ("the boolean plan is believed better but has 3 frame(s) the nets do not believe safe and 2 frame(s) "
            "outside the nets' domain; the learned plan is kept") in note["reason"]
    assert "believed better" not in choose({"learned": boolean, "boolean": learned}, target)[1]["reason"]
