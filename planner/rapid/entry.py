"""Entering the wood: a move from the air into the board comes straight down, the tool held steady.

``carve rapid`` enters each cut from its approach target, frame 0 lifted ``clearance_mm`` above the
board's top with frame 0's x, y and orientation (writer ``_cut_targets``), by a MoveL straight down
to frame 0 (``render``). A move from a target above the board's top (z > 0 in the work object, whose
origin is the board's top corner) to one in the wood (z < 0) that starts anywhere else drives the
gouge sideways, or turning, through the wood from the surface to that target: a groove no plan
holds. Such a move is what is left when a cut's approach is deleted, the last cut's retract then
leading into the next cut's first frame. A move from a target on the top (z = 0, a frame at depth 0)
is a cut ramping in from the surface, held to its heading as every cut is (``heading``). The
program's first move starts wherever the robot stands, so it may not go into the wood at all.

Positions are compared as written, in each move's work object (carve rapid writes one, ``wBoard``).
"""

import math

from planner.rapid.cut_order import _angle_deg
from planner.rapid.zones import IN_WOOD_MM

MAX_ENTRY_OFFSET_MM = 0.01
"""How far (horizontally) a move into the wood may start off the vertical through its target: the
writer gives the approach frame 0's own x and y, both rounded to its 0.001 mm, so they agree to the
digit; ten of those steps, as ``plan_poses.POSITION_TOLERANCE_MM`` allows a frame off its plan."""
MAX_ENTRY_TURN_DEG = 0.01
"""How far a move into the wood may turn the tool: the writer gives the approach frame 0's own
orientation, written alike to 8 decimals; 0.01 deg, as ``plan_poses.ORIENTATION_TOLERANCE_DEG``."""


def entry_problems(moves: list) -> list:
    """``("entry", message)`` for every move from above the board's top into the wood that does not come
    straight down onto its target, the tool unturned, and for a first move that goes into the wood.

    ``moves`` are the ``reach.Move`` s in the order ``main`` runs them.
    """
    problems = []
    if moves and moves[0].target.trans_mm[2] < IN_WOOD_MM:
        first = moves[0]
        problems.append(("entry", f"{first.label()}: the program's first move goes into the wood (z = "
                                  f"{float(first.target.trans_mm[2]):g} mm) from wherever the robot stands; carve "
                                  "rapid's first move is to the approach above the first cut"))
    for before, move in zip(moves, moves[1:]):
        start, end = before.target.trans_mm, move.target.trans_mm
        if not (end[2] < IN_WOOD_MM < start[2]):
            continue
        offset_mm = math.hypot(float(end[0]) - float(start[0]), float(end[1]) - float(start[1]))
        turn_deg = _angle_deg(before.target.rot_wxyz, move.target.rot_wxyz)
        if offset_mm > MAX_ENTRY_OFFSET_MM or turn_deg > MAX_ENTRY_TURN_DEG:
            problems.append(("entry", f"{move.label()}: goes into the wood (z = {float(end[2]):g} mm) from "
                                      f"{before.target.name} (z = {float(start[2]):g} mm) {offset_mm:.4g} mm to the "
                                      f"side, turning the tool {turn_deg:.4g} deg; a move into the wood must come "
                                      f"straight down, at most {MAX_ENTRY_OFFSET_MM:g} mm off the vertical and "
                                      f"{MAX_ENTRY_TURN_DEG:g} deg turned, as from carve rapid's approach"))
    return problems
