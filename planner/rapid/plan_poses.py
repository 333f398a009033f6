"""A read-back program's frame targets against the plan they claim to be: where the gouge is, how it is held.

With ``--plan``, each move to ``cK_F`` (``feeds.TARGET_NAME``) must put the tool where frame F of the
plan's cut K puts it, in the work object: the frame's x, y, its edge ``surface_mm + depth_mm`` below
the board's top, the shaft at its tool angle along its heading (``BoardFrames.tcp_targets``, as
``carve rapid`` writes them). A target moved, sunk or turned after writing would carve another groove
than the plan's while every other check still passed. The approach and retract targets are left to the
floor and reach checks: their height is the writer's ``--clearance-mm``, which the plan does not hold.
"""

import numpy as np

from planner.rapid.cut_order import _angle_deg, _cut_and_frame
from planner.rapid.data import quaternion_wxyz
from robot_model import BoardFrames, WorkObject

POSITION_TOLERANCE_MM = 0.01
"""How far a frame's target may lie from the plan's frame: the writer rounds positions to 0.001 mm."""
ORIENTATION_TOLERANCE_DEG = 0.01
"""How far its orientation may turn from the plan's: the writer rounds quaternions to 1e-8 (about 1e-6 deg)."""


def plan_pose_problems(moves: list, plan) -> list:
    """``("plan", message)`` for every move to a frame target off its plan frame's position or orientation.

    A target that names no frame of the plan is left to ``planned_feed_problems``, which names it.
    """
    expected = {}
    for k, cut in enumerate(plan.cuts, start=1):
        for f, (point, rotation) in enumerate(_board_poses(cut.frames)):
            expected[k, f] = point, rotation
    problems = []
    for move in moves:
        found = _cut_and_frame(move.target.name)
        if found is None or (found[0], found[1]) not in expected:
            continue
        k, f = found
        point, rotation = expected[k, f]
        cut_id = plan.cuts[k - 1].id
        off_mm = float(np.linalg.norm(np.asarray(move.target.trans_mm, float) - point))
        if off_mm > POSITION_TOLERANCE_MM:
            found_at, planned_at = (", ".join(f"{v:.3f}" for v in p) for p in (move.target.trans_mm, point))
            problems.append(("plan", f"{move.label()}: at [{found_at}] mm, lies {off_mm:.4g} mm from frame {f} of "
                                     f"plan cut {cut_id!r}, at [{planned_at}] mm in the work object; a frame's target "
                                     f"must be within {POSITION_TOLERANCE_MM:g} mm of it"))
            continue
        turned_deg = _angle_deg(rotation, move.target.rot_wxyz)
        if turned_deg > ORIENTATION_TOLERANCE_DEG:
            frame = plan.cuts[k - 1].frames[f]
            problems.append(("plan", f"{move.label()}: holds the tool {turned_deg:.4g} deg off frame {f} of plan cut "
                                     f"{cut_id!r} (tool angle {frame['tool_angle_deg']:g} deg, heading "
                                     f"{frame['heading_deg']:g} deg); a frame's target must be within "
                                     f"{ORIENTATION_TOLERANCE_DEG:g} deg of it"))
    return problems


def _board_poses(frames) -> list:
    """Each frame's TCP in the board's frame: (point in mm, quaternion w, x, y, z)."""
    edge = [frame.get("surface_mm", 0.0) + frame["depth_mm"] for frame in frames]
    column = lambda key: [frame[key] for frame in frames]
    board = WorkObject()
    poses = BoardFrames(column("x_mm"), column("y_mm"), column("heading_deg"), column("tool_angle_deg"),
                        edge).tcp_targets(board)
    in_board = [board.pose().actInv(pose) for pose in poses]
    return [(pose.translation * 1000.0, quaternion_wxyz(pose.rotation)) for pose in in_board]
