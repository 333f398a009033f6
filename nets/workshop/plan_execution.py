"""Carrying out a plan (contract 2) in the virtual workshop, frame by frame.

This is the ground truth plans are judged on: the frames' commands go through the same
mechanics that generated the training data, on the plan's wood and tool, and what comes
back is what the wood did, not what the planner predicted. A frame's ``depth_mm`` is the
edge's commanded depth below the wood surface the cut meets.
"""

from dataclasses import dataclass
from pathlib import PurePath
from typing import Mapping

import numpy as np

from nets.errors import NetsError
from nets.frame_limits import GRAIN_CONSISTENCY_DEG, grain_angle_deg
from nets.workshop.commands import FrameCommands
from nets.workshop.physics import FrameOutcomes
from nets.workshop.woods import check_wood_seed, draw_wood
from nets.workshop.workshop import Workshop
from robot_model.gouge import DEFAULT_GOUGE, Gouge
from robot_model.values import a_type, shown

PLAN_VERSION = 1
_FRAME_FIELDS = ("x_mm", "y_mm", "heading_deg", "s_mm", "grain_angle_deg", "tool_angle_deg",
                 "depth_mm", "feed_mm_s", "target_length_mm")
_LARGEST_FLOAT = float(np.finfo(np.float64).max)
KNOWN_GOUGES = {DEFAULT_GOUGE.name: DEFAULT_GOUGE}


@dataclass(frozen=True)
class PlanExecution:
    """What the workshop did with a plan (simulated), frame by frame.

    Attributes
    ----------
    cut_ids : list of str
        The plan's cut ids, in order.
    cut_of_frame : ndarray of int, shape (n_frames,)
        Index into ``cut_ids`` of each frame.
    x_mm, y_mm, heading_deg : ndarray, shape (n_frames,)
        Where each frame is on the board.
    outcomes : FrameOutcomes
        True depth, width, force, length and labels at each frame.
    cutting_time_s : float
        Time the tool spends cutting: each frame's share of its cut's path over its feed.
    """

    cut_ids: list
    cut_of_frame: np.ndarray
    x_mm: np.ndarray
    y_mm: np.ndarray
    heading_deg: np.ndarray
    outcomes: FrameOutcomes
    cutting_time_s: float

    @property
    def tool_damaging_frames(self) -> int:
        return int(self.outcomes.tool_damaging.sum())

    @property
    def no_removal_frames(self) -> int:
        return int((~self.outcomes.material_removal).sum())


def execute_plan(plan: Mapping, seed: int = 0, past_reach: bool = False) -> PlanExecution:
    """Carve every cut of a plan (contract 2, parsed JSON) on the workshop.

    Parameters
    ----------
    plan : mapping
        The plan as parsed from its JSON. Its board's optional ``wood_seed`` picks the wood of
        its species (:func:`nets.workshop.woods.draw_wood`); without it, the nominal wood.
    seed : int
        Fixes the board's wood fields and its scatter.
    past_reach : bool
        Carve frame depths past the gouge's reach (see :meth:`Workshop.carve`) rather than refuse them:
        ``planner.evaluate``'s depths are the cut into the true surface, deeper where earlier cuts stalled.

    Raises
    ------
    NetsError
        For a plan that breaks contract 2, naming the cut, the frame and the field.
    """
    if not isinstance(plan, Mapping):   # named as what it is: "version is None" sent a caller looking for a field
        hint = ("its to_dict() gives the plan's dict" if callable(getattr(plan, "to_dict", None)) else
                "a path is no plan: read the JSON file first (json.load)" if isinstance(plan, (str, PurePath)) else
                "a plan's dict is parsed JSON with version, board, tool and cuts")
        raise NetsError(f"plan is {a_type(plan)} ({shown(plan)}); execute_plan takes a plan as a dict (contract 2, "
                        f"parsed JSON): {hint}")
    version = plan.get("version")
    if isinstance(version, bool) or version != PLAN_VERSION:   # true == 1 in Python, not in a plan
        raise NetsError(f"plan version is {version!r}; this workshop executes version {PLAN_VERSION}")
    board = _section(plan, "board", ("grain_direction_deg", "species"))
    gouge = _gouge(_section(plan, "tool", ("width_mm", "radius_mm")))
    cuts = plan.get("cuts")
    if not isinstance(cuts, list) or not cuts:
        raise NetsError("plan has no cuts; 'cuts' must be a non-empty list")
    grain_direction = _number(board, "grain_direction_deg", "plan board")
    wood = draw_wood(str(board["species"]), check_wood_seed(board.get("wood_seed"), "plan board wood_seed"))
    columns = {name: [] for name in _FRAME_FIELDS}
    cut_of_frame, frame_in_cut, cut_ids = [], [], []
    for c, cut in enumerate(cuts):
        cut_id = str(cut.get("id", f"#{c}")) if isinstance(cut, Mapping) else f"#{c}"
        frames = cut.get("frames") if isinstance(cut, Mapping) else None
        if not isinstance(frames, list) or not frames:
            raise NetsError(f"cut {cut_id!r} has no frames; 'frames' must be a non-empty list")
        for f, frame in enumerate(frames):
            where = f"frame {f} of cut {cut_id!r}"
            if not isinstance(frame, Mapping):
                raise NetsError(f"{where} is not an object")
            for name in _FRAME_FIELDS:
                columns[name].append(_number(frame, name, where))
            cut_of_frame.append(c)
            frame_in_cut.append(f)
        cut_ids.append(cut_id)
    arrays = {name: np.asarray(values) for name, values in columns.items()}
    cut_of_frame = np.asarray(cut_of_frame)
    _check_grain(arrays, grain_direction, [f"frame {f} of cut {cut_ids[c]!r}"
                                          for c, f in zip(cut_of_frame, frame_in_cut)])
    commands = FrameCommands(cut=cut_of_frame, s_mm=arrays["s_mm"], tool_angle_deg=arrays["tool_angle_deg"],
                             grain_angle_deg=arrays["grain_angle_deg"], feed_mm_s=arrays["feed_mm_s"],
                             target_depth_mm=arrays["depth_mm"], target_length_mm=arrays["target_length_mm"],
                             x_mm=arrays["x_mm"], y_mm=arrays["y_mm"])
    workshop = Workshop.of_wood(wood, gouge=gouge, seed=seed)
    outcomes = workshop.carve(commands, grain_direction_deg=grain_direction, past_reach=past_reach)
    return PlanExecution(cut_ids, cut_of_frame, arrays["x_mm"], arrays["y_mm"], arrays["heading_deg"],
                         outcomes, _cutting_time_s(commands))


def _check_grain(arrays, grain_direction, frame_names):
    """A frame's grain angle must agree with its heading; a plan that says otherwise is wrong."""
    expected = grain_angle_deg(arrays["heading_deg"], grain_direction)
    off = np.abs(expected - arrays["grain_angle_deg"]) > GRAIN_CONSISTENCY_DEG
    if off.any():
        i = int(np.flatnonzero(off)[0])
        raise NetsError(
            f"grain_angle_deg in {frame_names[i]} is {float(arrays['grain_angle_deg'][i])!r}, but its heading "
            f"{float(arrays['heading_deg'][i])!r} deg on a board with grain at {grain_direction!r} deg gives "
            f"{float(expected[i]):.2f}; they must agree within {GRAIN_CONSISTENCY_DEG} deg")


def _cutting_time_s(commands: FrameCommands) -> float:
    """Path length over feed, frame by frame; the first frame of a cut covers the path from s = 0."""
    new_cut = np.r_[True, commands.cut[1:] != commands.cut[:-1]]
    step = np.where(new_cut, commands.s_mm, np.diff(commands.s_mm, prepend=0.0))
    return float(np.sum(step / commands.feed_mm_s))


def _gouge(tool: Mapping) -> Gouge:
    name = str(tool.get("name", "custom"))
    width, radius = _number(tool, "width_mm", "plan tool"), _number(tool, "radius_mm", "plan tool")
    known = KNOWN_GOUGES.get(name)
    if known is not None and (known.width_mm, known.radius_mm) == (width, radius):
        return known
    return Gouge.of_size(width, radius, name=name)


def _section(plan, name, required):
    section = plan.get(name)
    if not isinstance(section, Mapping):
        raise NetsError(f"plan has no {name!r} object; contract 2 needs one with {', '.join(required)}")
    for key in required:
        if key not in section:
            raise NetsError(f"plan {name} has no {key!r}")
    return section


def _number(mapping, key, where) -> float:
    if key not in mapping:
        raise NetsError(f"{where} has no {key!r}")
    value = mapping[key]
    # an int too big for a float is not finite either: float() of it overflows
    if isinstance(value, bool) or not isinstance(value, (int, float)) or abs(value) > _LARGEST_FLOAT \
            or not np.isfinite(value):
        shown = repr(value) if len(repr(value)) <= 40 else repr(value)[:37] + "..."
        raise NetsError(f"{key} in {where} is {shown}; it must be a finite number")
    return float(value)
