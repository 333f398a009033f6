"""Never worse than geometry, in the nets' own belief.

The learned planner's claim is that its nets carve a target better than Boolean geometry does.
It can check that claim before a plan leaves it: the same nets predict what the Boolean and
constant plans of the same layout would carve, frame by frame and pass by pass, exactly as they
predict the learned plan's cuts; the learned plan is returned only when its believed error
inside the target region is no worse than theirs. Otherwise the better geometric plan is
returned, with the nets' predictions on its frames and a note that says why, provided the
classifier believes every one of its frames safe and every one lies inside the nets' domain of
validity; a plan the nets cannot vouch for is never chosen for its believed accuracy.

This is a judgement in belief, not in wood: it cannot see the nets' own errors (the
evaluation's ``belief_vs_carved`` figure measures those on the workshop).
"""

from dataclasses import dataclass, field

import numpy as np

from planner.grooves import cut_groove, half_segment_mm
from planner.plan import Cut, Plan
from robot_model.gouge import Gouge
from targets.carving import carve
from targets.heightfield import Heightfield
from targets.metrics import REGION_TOLERANCE_MM

_NO_CHIP_MM = 1e-6


@dataclass(frozen=True)
class NetsCarving:
    """What the nets predict a plan carves, pass by pass.

    Attributes
    ----------
    surface : Heightfield
        The carved surface the nets predict.
    predicted : dict of str to list
        Per cut id, the nets' prediction at each frame (``depth_mm``, ``width_mm``,
        ``length_mm``, ``force_n``, ``p_tool_damaging``, ``p_material_removal``,
        ``p_success``), each frame's chip taken against the surface the earlier passes are
        predicted to have left.
    unsafe_frames : int
        Frames the classifier's ensemble mean does not call a success, or calls tool-damaging, or
        whose predicted force passes ``force_ceiling_n`` (the learned planner's force margin).
    outside_domain_frames : int
        Frames whose chip is at least the shallowest trained cut but which lie outside the nets'
        domain of validity, where their prediction vouches for nothing.
    """

    surface: Heightfield
    predicted: dict = field(repr=False)
    unsafe_frames: int
    outside_domain_frames: int = 0

    def region_rmse_mm(self, target: Heightfield, tolerance_mm: float = REGION_TOLERANCE_MM) -> float:
        """RMSE against ``target`` inside its region (where it is deeper than ``tolerance_mm``)."""
        region = target.depth_mm > tolerance_mm
        if not region.any():
            return 0.0
        return float(np.sqrt(np.mean((self.surface.depth_mm - target.depth_mm)[region] ** 2)))


def nets_carving(plan: Plan, target: Heightfield, bundle, force_ceiling_n: float = np.inf) -> NetsCarving:
    """Carve ``plan`` over ``target``'s grid with the nets of ``bundle`` instead of the wood.

    Each frame's edge goes to its planned depth below the board's top (``surface_mm`` plus
    ``depth_mm``), as the robot guides it; its chip is that depth less the surface the nets
    predict the earlier passes left there, and the forward net predicts the groove of that chip.
    A frame whose predicted force passes ``force_ceiling_n`` counts as unsafe.

    Examples
    --------
    >>> from nets.default_bundle import load_default_bundle
    >>> from planner.panel import PanelSettings, plan_panel
    >>> from targets.patterns import pattern
    >>> target = pattern("flutes", pixel_mm=2.0)
    >>> boolean = plan_panel(target, "boolean", None, PanelSettings(workers=1, progress=False)).plan
    >>> belief = nets_carving(boolean, target, load_default_bundle())
    >>> 0.0 < belief.region_rmse_mm(target) < 1.0
    True
    """
    forward, classifier = bundle["forward"], bundle["classifier"]
    gouge = Gouge.of_size(float(plan.tool["width_mm"]), float(plan.tool["radius_mm"]), name=str(plan.tool.get("name")))
    current = target.with_depth(np.zeros(target.shape))
    predicted, unsafe, outside = {}, 0, 0
    shallowest = float(dict(zip(bundle.domain.columns, bundle.domain.low)).get("target_depth_mm", 0.0))
    for index in plan.passes():
        grooves = []
        for cut in (c for c in plan.cuts if c.pass_index == index):
            column = lambda key, default=None: np.array([f.get(key, default) for f in cut.frames], float)
            x, y = column("x_mm"), column("y_mm")
            met = current.depth_at(x, y)
            chip = np.maximum(column("surface_mm", 0.0) + column("depth_mm") - met, 0.0)
            inputs = {"tool_angle_deg": column("tool_angle_deg"), "grain_angle_deg": column("grain_angle_deg"),
                      "feed_mm_s": column("feed_mm_s"), "target_depth_mm": chip,
                      "target_length_mm": column("target_length_mm"), "s_mm": column("s_mm")}
            out = forward.predict(np.column_stack([inputs[name] for name in forward.inputs]))
            logits = classifier.predict(np.column_stack([inputs[name] for name in classifier.inputs]))
            cutting = chip > _NO_CHIP_MM   # a frame whose edge stays above the wood cuts nothing
            frame = {name: np.where(cutting, np.maximum(out[:, k], 0.0), 0.0) for k, name in enumerate(forward.outputs)}
            probability = 1.0 / (1.0 + np.exp(-np.asarray(logits, float)))
            for k, label in enumerate(classifier.outputs):
                frame[f"p_{label}"] = probability[:, k]
            overloaded = frame["force_n"] > force_ceiling_n
            unsafe += int(np.sum(cutting & ((frame["p_success"] < 0.5) | (frame["p_tool_damaging"] > 0.5) | overloaded)))
            inside = bundle.domain.contains(np.column_stack([inputs[name] for name in bundle.domain.columns]))
            # A chip thinner than any trained cut is not counted: whatever the nets say of it, it
            # moves the surface by less than the shallowest cut they know.
            outside += int(np.sum((chip >= shallowest) & ~np.asarray(inside, bool)))
            predicted[cut.id] = frame
            headings = column("heading_deg")
            grooves.append(cut_groove(x, y, headings, half_segment_mm(column("s_mm")), met, frame["depth_mm"],
                                      frame["width_mm"], gouge, cut.id))
        current = carve(current, grooves)
    return NetsCarving(current, predicted, unsafe, outside)


def with_predictions(plan: Plan, carving: NetsCarving, planner: str, note: dict) -> Plan:
    """``plan`` with the nets' predictions on every frame, labelled as ``planner``'s, with ``note``."""
    cuts = []
    for cut in plan.cuts:
        values = carving.predicted[cut.id]
        frames = tuple({**f, "predicted": {key: float(v[k]) for key, v in values.items()}}
                       for k, f in enumerate(cut.frames))
        cuts.append(Cut(cut.id, cut.pass_index, frames))
    return Plan(board=plan.board, tool=plan.tool, cuts=tuple(cuts), planner=planner,
                notes=tuple(plan.notes) + (note,), robot=plan.robot)


def choose(candidates: dict, target: Heightfield) -> tuple:
    """The name of the candidate to return, and the note that says why.

    ``candidates`` maps a planner's name to its :class:`NetsCarving`, the learned plan first.
    The learned plan is kept unless a candidate the classifier believes safe, and whose every
    cutting frame is inside the nets' domain (the learned planner's own standard: where the nets
    have seen no cut, their belief vouches for nothing), is believed strictly more accurate
    inside the target region.
    """
    errors = {name: carving.region_rmse_mm(target) for name, carving in candidates.items()}
    learned = next(iter(candidates))
    safe = [name for name, carving in candidates.items()
            if name != learned and carving.unsafe_frames == 0 and carving.outside_domain_frames == 0]
    better = min(safe, key=errors.get, default=None)
    shown = ", ".join(f"{name} {error:.3f} mm" for name, error in errors.items())
    if better is None or errors[better] >= errors[learned]:
        # A candidate believed better but not taken is named with the frames that kept it out, so that
        # the note does not read as the guard preferring a worse plan.
        passed_over = [f"the {name} plan is believed better but has {_untrusted(candidates[name])}"
                       for name in candidates if name != learned and name not in safe and errors[name] < errors[learned]]
        why = "".join(f"; {text}" for text in passed_over)
        return learned, {"stroke": None, "action": "checked",
                         "reason": f"checked: believed region RMSE {shown}{why}; the learned plan is kept"}
    return better, {"stroke": None, "action": "fallback",
                    "reason": f"fallback: believed region RMSE {shown}; the {better} plan of the same layout is "
                              f"believed better, and every frame of it safe and inside the nets' domain, so its "
                              f"commands are returned"}


def _untrusted(carving: NetsCarving) -> str:
    parts = [f"{carving.unsafe_frames} frame(s) the nets do not believe safe"] if carving.unsafe_frames else []
    if carving.outside_domain_frames:
        parts.append(f"{carving.outside_domain_frames} frame(s) outside the nets' domain")
    return " and ".join(parts)
