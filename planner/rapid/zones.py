"""Corner zones in the wood: how far a zone lets the gouge leave the programmed path there.

A move's zone lets the robot round the corner at its target instead of stopping there: the path
leaves the incoming segment ``r`` before the target and joins the outgoing one ``r`` after it, ``r``
the zone's ``pzone_tcp``, which the controller cuts to half of the shorter of the two segments (ABB,
*RAPID Instructions, Functions and Data types*, zonedata). Rounded as a parabola through those two
points, the path passes the corner at ``r * sin(turn / 2) / 2`` from it, ``turn`` the angle between
the segments. In the air that is only a shorter path; at a target in the wood it is a groove cut
somewhere the plan did not say: deeper or shallower, or across the corner where the gouge plunges
into the board or leaves it. ``carve rapid`` writes ``fine`` at each cut's first and last frame and
``z1`` between (at most 0.5 mm off a corner; 0.19 mm where a random Boolean plan's path bends 44 deg in depth).
"""

import math

import numpy as np

from planner.rapid.data import ZoneData

MAX_CORNER_OFFSET_MM = 0.5
"""How far a zone may round the path off a target in the wood: the tolerance plans are judged to (the
share of the target region carved within 0.5 mm), so rounding alone never puts a groove out of it.
``z1``, which ``carve rapid`` writes between a cut's frames, rounds at most 0.5 mm at any turn; a larger
zone where the gouge plunges or a cut bends in depth rounds more (``z5`` at a plunge: 1.77 mm)."""
IN_WOOD_MM = 0.0
"""A target with z below this in the work object (whose origin is on the board's top) is in the wood."""


def predefined_zone(name: str) -> ZoneData:
    """The controller's zone of that name (``fine``, ``z0`` to ``z200``): ``z0``'s corner is 0.3 mm.

    Examples
    --------
    >>> predefined_zone("z10").pzone_tcp_mm, predefined_zone("fine").finep
    (10.0, True)
    """
    lower = name.lower()
    size = 0.0 if lower == "fine" else 0.3 if lower == "z0" else float(lower[1:])
    return ZoneData(name, lower == "fine", size, f"predefined zonedata {lower}")


def zone_problems(moves: list) -> list:
    """``("zone", message)`` for every move to a target in the wood whose zone rounds the path farther
    than ``MAX_CORNER_OFFSET_MM`` from it (``moves`` as the program runs them, zones resolved)."""
    problems = []
    for before, move, after in zip(moves, moves[1:], moves[2:]):
        zone = move.zone
        if zone is None or zone.finep or zone.pzone_tcp_mm <= 0.0 or move.target.trans_mm[2] >= IN_WOOD_MM:
            continue
        here = np.asarray(move.target.trans_mm, float)
        incoming, outgoing = here - np.asarray(before.target.trans_mm, float), \
            np.asarray(after.target.trans_mm, float) - here
        lengths = float(np.linalg.norm(incoming)), float(np.linalg.norm(outgoing))
        if min(lengths) <= 0.0:
            continue
        radius = min(zone.pzone_tcp_mm, lengths[0] / 2.0, lengths[1] / 2.0)
        cosine = float(np.dot(incoming, outgoing)) / (lengths[0] * lengths[1])
        turn = math.acos(max(-1.0, min(1.0, cosine)))
        offset = radius * math.sin(turn / 2.0) / 2.0
        if offset > MAX_CORNER_OFFSET_MM:
            problems.append(("zone", f"{move.label()}: {zone.name} rounds the path {offset:.3g} mm off this target, "
                                     f"{-here[2]:g} mm in the wood, where the path turns {math.degrees(turn):.3g} deg; "
                                     f"a zone in the wood may round it at most {MAX_CORNER_OFFSET_MM:g} mm (use fine or "
                                     "a smaller zone)"))
    return problems
