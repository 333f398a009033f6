"""Judging a plan in closed loop: carve it on the virtual workshop and compare with the target.

The robot follows each frame's edge depth below the board's top (the plan's surface plus its
depth); the wood it meets is what earlier passes really carved, not what the planner expected.
So, pass by pass, each frame's commanded cut is its edge depth minus the true surface there, the
workshop carves it (simulated: the ground truth), and the realised grooves are swept into the
heightfield the next pass meets.
"""

from dataclasses import asdict, dataclass, field

import numpy as np

from nets.workshop import execute_plan
from nets.workshop.designer_labels import SIMULATED_DESIGNER_LABELS
from planner.errors import PlannerError
from planner.plan import Plan
from robot_model.gouge import Gouge
from targets.carving import carve, stroke_below_surface
from targets.heightfield import Heightfield
from targets.metrics import surface_error


@dataclass(frozen=True)
class Evaluation:
    """What the workshop carved, against the target (all simulated).

    Attributes
    ----------
    surface : dict
        :class:`targets.metrics.SurfaceError` fields: RMSE, MAE, largest overcut and undercut,
        removed and target volume, coverage.
    tool_damaging_frames, no_removal_frames, frames : int
    cutting_time_s : float
        Path length over feed, summed over every frame.
    removal_per_minute_mm3 : float
        Removed volume per minute of cutting.
    designer_label_frames : dict of str to int
        Frames, over every pass, that the workshop marks with each simulated designer label
        (``rough_surface``: torn deeper than 0.3 mm; :mod:`nets.workshop.designer_labels`).
    """

    surface: dict
    tool_damaging_frames: int
    no_removal_frames: int
    frames: int
    cutting_time_s: float
    removal_per_minute_mm3: float
    designer_label_frames: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"simulated": True, **asdict(self)}


def evaluate_plan(plan: Plan, target: Heightfield, seed: int = 0) -> tuple:
    """Carve ``plan`` on the workshop over ``target``'s grid; returns (Evaluation, carved Heightfield)."""
    _check_board(plan, target)
    gouge = Gouge.of_size(float(plan.tool["width_mm"]), float(plan.tool["radius_mm"]), name=str(plan.tool.get("name")))
    carved = target.with_depth(np.zeros(target.shape))
    damaging = no_removal = frames = 0
    labelled = dict.fromkeys(SIMULATED_DESIGNER_LABELS, 0)
    time_s = 0.0
    for index in plan.passes():
        cuts = [c for c in plan.cuts if c.pass_index == index]
        commanded = []
        for cut in cuts:
            x = np.array([f["x_mm"] for f in cut.frames])
            y = np.array([f["y_mm"] for f in cut.frames])
            edge = np.array([f.get("surface_mm", 0.0) + f["depth_mm"] for f in cut.frames])
            true_surface = carved.depth_at(x, y)
            chip = np.maximum(edge - true_surface, 0.0)
            commanded.append((cut, x, y, true_surface, chip))
        run = execute_plan(_sub_plan(plan, commanded), seed=seed)
        out = run.outcomes
        strokes = []
        for c, (cut, x, y, true_surface, _) in enumerate(commanded):
            rows = run.cut_of_frame == c
            strokes.append(_realised_stroke(cut, x, y, true_surface, out.depth_mm[rows], out.width_mm[rows], gouge))
        carved = carve(carved, strokes)
        damaging += run.tool_damaging_frames
        no_removal += run.no_removal_frames
        for name, label in SIMULATED_DESIGNER_LABELS.items():
            labelled[name] += int(label.label(out).sum())
        frames += len(out.depth_mm)
        time_s += run.cutting_time_s
    error = surface_error(carved, target)
    per_minute = error.removed_volume_mm3 / (time_s / 60.0) if time_s > 0 else 0.0
    return Evaluation(error.to_dict(), damaging, no_removal, frames, time_s, per_minute, labelled), carved


def _sub_plan(plan, commanded):
    """The pass as the workshop executes it: each frame's depth is the cut into the true surface."""
    cuts = []
    for cut, _, _, _, chip in commanded:
        frames = [{**frame, "depth_mm": float(d)} for frame, d in zip(cut.frames, chip)]
        cuts.append({"id": cut.id, "pass": cut.pass_index, "frames": frames})
    return {"version": 1, "board": plan.board, "tool": plan.tool, "cuts": cuts}


def _realised_stroke(cut, x, y, surface, depth, width, gouge):
    """The groove a cut really left, from segment end to end (frames sit mid-segment)."""
    heading = np.deg2rad(cut.frames[0]["heading_deg"])
    s = np.array([f["s_mm"] for f in cut.frames])
    half = 0.5 * (s[1] - s[0]) if len(s) > 1 else s[0]
    c, d = np.cos(heading), np.sin(heading)
    ends = lambda v: np.r_[v[0], v, v[-1]]
    xs = np.r_[x[0] - half * c, x, x[-1] + half * c]
    ys = np.r_[y[0] - half * d, y, y[-1] + half * d]
    return stroke_below_surface(xs, ys, ends(surface), ends(depth), ends(width), gouge, cut.id)


def _check_board(plan, target):
    board = target.board
    for key, value in (("length_mm", board.length_mm), ("width_mm", board.width_mm)):
        if abs(float(plan.board[key]) - value) > 1e-6:
            raise PlannerError(f"the plan's board {key} is {plan.board[key]} but the target's is {value:g}; evaluate a "
                               "plan against the target it was planned for")
