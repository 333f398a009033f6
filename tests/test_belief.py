"""The plan's belief (planner.belief) and how the evaluation reports it beside the carving."""

import json

import numpy as np
import pytest

from planner.belief import believed_surface
from planner.errors import PlannerError
from planner.evaluate import evaluate_plan
from planner.panel import PanelSettings, plan_panel
from planner.plan import Plan
from robot_model.gouge import DEFAULT_GOUGE
from robot_model.tolerances import TOLERANCES
from targets.board import Board
from targets.carving import Stroke, carve
from targets.heightfield import Heightfield
from targets.patterns import pattern

SMALL = Board(120, 60, 40)


@pytest.fixture(scope="module")
def boolean():
    """A Boolean plan of a relief deeper than one pass: its predictions are the ideal gouge's."""
    target = pattern("waves", pixel_mm=2.0, board=SMALL)
    return target, plan_panel(target, "boolean", None, PanelSettings(workers=1, progress=False))


def _hand_plan(frames_predicted=True):
    """One straight cut along x at y = 30 mm, 2 mm deep, frames 5 mm apart from x = 12.5 mm."""
    frames = []
    for k in range(4):
        frame = {"x_mm": 12.5 + 5 * k, "y_mm": 30.0, "heading_deg": 0.0, "s_mm": 2.5 + 5 * k, "grain_angle_deg": 0.0,
                 "tool_angle_deg": 30.0, "depth_mm": 2.0, "feed_mm_s": 10.0, "target_length_mm": 20.0}
        if frames_predicted:
            frame["predicted"] = {"depth_mm": 2.0, "width_mm": float(DEFAULT_GOUGE.width_at_depth(2.0))}
        frames.append(frame)
    return Plan.from_dict({"version": 1, "board": SMALL.to_dict(),
                           "tool": {"name": DEFAULT_GOUGE.name, "width_mm": DEFAULT_GOUGE.width_mm,
                                    "radius_mm": DEFAULT_GOUGE.radius_mm},
                           "cuts": [{"id": "c1", "pass": 0, "frames": frames}]})


def test_the_belief_of_ideal_gouge_predictions_is_what_the_planner_expected(boolean):
    target, result = boolean
    assert len(result.plan.passes()) > 1   # later passes' frames carry the surface the planner expected
    belief = believed_surface(result.plan, target)
    assert np.abs(belief.depth_mm - result.predicted.depth_mm).max() <= TOLERANCES.geometry_mm


def test_the_belief_of_a_hand_made_cut_is_the_ideal_gouge_swept_end_to_end():
    flat = Heightfield.flat(SMALL, 1.0)
    # The cut runs from x = 10 mm (half a frame spacing before its first frame) to 30 mm.
    oracle = carve(flat, [Stroke.of_gouge(np.array([10.0, 12.5, 17.5, 22.5, 27.5, 30.0]), np.full(6, 30.0),
                                          np.full(6, 2.0), DEFAULT_GOUGE)])
    belief = believed_surface(_hand_plan(), flat)
    assert np.abs(belief.depth_mm - oracle.depth_mm).max() <= TOLERANCES.geometry_mm
    assert belief.max_depth_mm == pytest.approx(2.0, abs=0.05)


def test_a_plan_without_predictions_has_no_belief():
    flat = Heightfield.flat(SMALL, 2.0)
    assert believed_surface(_hand_plan(frames_predicted=False), flat) is None
    data = _hand_plan().to_dict()
    del data["cuts"][0]["frames"][2]["predicted"]["width_mm"]   # one frame short of a prediction is enough
    assert believed_surface(Plan.from_dict(data), flat) is None
    evaluation, _ = evaluate_plan(_hand_plan(frames_predicted=False), flat)
    assert evaluation.belief is None and evaluation.to_dict()["belief"] is None


def test_a_plan_for_another_board_is_refused():
    with pytest.raises(PlannerError, match="the plan's board length_mm is 120 but the target's is 60"):
        believed_surface(_hand_plan(), Heightfield.flat(Board(60, 60, 40), 2.0))


def test_the_evaluation_reports_the_belief_beside_the_carving(boolean):
    target, result = boolean
    evaluation, carved = evaluate_plan(result.plan, target)
    d = json.loads(json.dumps(evaluation.to_dict(), allow_nan=False))
    assert d["simulated"] is True
    belief = d["belief"]
    assert set(d["surface"]) < set(belief) and "belief_vs_carved_region_rmse_mm" in belief
    believed = believed_surface(result.plan, target).depth_mm
    region = target.depth_mm > belief["region_tolerance_mm"]
    gap = believed[region] - carved.depth_mm[region]
    assert belief["belief_vs_carved_region_rmse_mm"] == pytest.approx(np.sqrt(np.mean(gap**2)), abs=1e-12)
    assert belief["region_pixels"] == d["surface"]["region_pixels"] == int(region.sum())
    assert 0 < d["surface"]["region_rmse_mm"] and d["surface"]["region_rmse_mm"] > d["surface"]["rmse_mm"]
