"""Driving the gouge edge first: every MoveL through the wood runs along the tool's heading.

A gouge cuts edge first; run back, heel first, it tears the wood instead. ``carve rapid`` leans the
tool's shaft along each frame's heading (``BoardFrames.tcp_targets``: the TCP frame's z axis is
``cos(angle) h - sin(angle) up``, ``h`` the heading), and a plan holds each frame's heading within
``plan_checks.MAX_HEADING_OFF_TRAVEL_DEG`` of its cut's travel to and from its neighbours. So a MoveL
through the wood (both its targets at or below the board's top, z <= 0 in the work object, and one
in the wood, z < 0: a frame at depth 0 is on the top) must travel, horizontally, within that angle of
the tool's heading at both its ends, the heading read back as the horizontal part of the target's
z axis. Two frames swapped make the gouge run back between them.

What the written numbers cannot tell is not checked: a vertical tool (angle 90 deg) has no heading,
and a move too short for its rounded ends to give a direction has none (``_rounding_deg``).
"""

import math

import numpy as np

from planner.plan_checks import MAX_HEADING_OFF_TRAVEL_DEG
from planner.rapid.zones import IN_WOOD_MM

WRITTEN_POSITION_STEP_MM = 0.001
"""The writer's rounding of positions (``render``: 3 decimals): each coordinate of each end is off its
planned value by at most half of it, so a horizontal move is off by at most sqrt(2) times it."""
WRITTEN_AXIS_ERROR = 1e-7
"""How far the shaft's direction read from a written quaternion (8 decimals, each off by at most 5e-9,
normalised here) may be from the planned one: a rotation's axes move at most 4 times as far as its
unit quaternion, under 4e-8; the horizontal part of a shaft shorter than this gives no heading."""


def heading_problems(moves: list) -> list:
    """``("travel", message)`` for every MoveL through the wood that runs more than
    MAX_HEADING_OFF_TRAVEL_DEG (and the written rounding) off the tool's heading at either end.

    ``moves`` are the ``reach.Move`` s in the order ``main`` runs them.
    """
    problems, checked = [], {}
    for before, move in zip(moves, moves[1:]):
        # A pair of moves is the same pair each time its routine is called: checked once, named each time.
        pair = (id(before), id(move))
        if pair not in checked:
            checked[pair] = _pair_problem(before, move)
        problems += checked[pair]
    return problems


def _pair_problem(before, move) -> list:
    """The problem of the MoveL ``move`` from ``before``'s target, in a list, or an empty list."""
    start, end = np.asarray(before.target.trans_mm, float), np.asarray(move.target.trans_mm, float)
    low, high = sorted((start[2], end[2]))
    if move.instruction.lower() != "movel" or not (high <= IN_WOOD_MM and low < IN_WOOD_MM):
        return []
    dx, dy = end[:2] - start[:2]
    travel_length_mm = math.hypot(dx, dy)
    travel_deg = math.degrees(math.atan2(dy, dx))
    for target in (before.target, move.target):
        axis = target.pose().rotation[:, 2]
        heading_length = math.hypot(axis[0], axis[1])
        limit_deg = MAX_HEADING_OFF_TRAVEL_DEG + _rounding_deg(travel_length_mm, heading_length)
        if limit_deg >= 180.0:
            continue
        heading_deg = math.degrees(math.atan2(axis[1], axis[0]))
        off_deg = abs((heading_deg - travel_deg + 180.0) % 360.0 - 180.0)
        if off_deg > limit_deg:
            return [("travel", f"{move.label()}: runs from {before.target.name} through the wood at "
                               f"{travel_deg:.1f} deg, {off_deg:.1f} deg off the tool's heading at "
                               f"{target.name} ({heading_deg:.1f} deg); a move in the wood must run "
                               f"within {MAX_HEADING_OFF_TRAVEL_DEG:g} deg of the heading at both its "
                               f"ends ({limit_deg:.4g} with the written rounding), the gouge driven "
                               "edge first, not heel first")]
    return []


def _rounding_deg(travel_length_mm: float, heading_length: float) -> float:
    """How far (degrees) the written rounding may turn a move's direction of travel and the tool's heading
    from the planned ones, together; 180 where either is too short to have a direction."""
    travel_error_mm = math.sqrt(2.0) * WRITTEN_POSITION_STEP_MM
    if travel_length_mm <= travel_error_mm or heading_length <= WRITTEN_AXIS_ERROR:
        return 180.0
    return math.degrees(math.asin(travel_error_mm / travel_length_mm) + math.asin(WRITTEN_AXIS_ERROR / heading_length))
