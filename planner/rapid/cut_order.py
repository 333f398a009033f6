"""A read-back program's cuts, by their targets' names (``feeds.TARGET_NAME``): frames in order, tool steady.

``render`` names cut K's frame targets ``cK_000`` ... ``cK_N`` and moves to each once, in order,
with a MoveL. Given the plan, each plan cut's frames must be moved to just so
(``frame_order_problems``): a frame left out, twice or out of turn drags the gouge back and forth
in the wood. With or without the plan, no MoveL between two targets of one cut may turn the tool
more than MAX_CUT_REORIENTATION_DEG (``reorientation_problems``).
"""

import math

from planner.rapid.feeds import AIR_TARGETS, TARGET_NAME

MAX_CUT_REORIENTATION_DEG = 135.0
"""The most a MoveL within one cut may turn the tool (degrees). carve rapid's programs turn it at most
5.0 deg per move (the hand plans of tests/test_rapid.py, whose tool angle steps 5 deg a frame) and
0.013 deg on the planned patterns (flutes, waves, rosette, dish, ripples). A valid plan may still ask
more: its frames' tool angles (0 to 90 deg) may jump from one frame to the next, and the writer wrote
a 45 deg turn the property test of tests/test_safety_invariants.py drew; 135 deg lets any such tool
angle step through and still refuses a tool swung round mid-cut (180 deg, pointing down to pointing up)."""


def _cut_and_frame(name: str):
    """``(cut number, frame)`` of a target ``render`` names, frame an int, ``"ret"`` or an air role; or None."""
    found = TARGET_NAME.fullmatch(name)
    if found is None:
        return None
    frame = found[2].lower()
    return int(found[1]), int(frame) if frame.isdigit() else frame


def reorientation_problems(moves: list) -> list:
    """``("reorientation", message)`` for every MoveL within one cut turning the tool over MAX_CUT_REORIENTATION_DEG.

    A move is within cut K when it and the move before it go to cut K's approach, frames or retract
    (``cK_app``, ``cK_F``, ``cK_ret``); the turn is the angle between the two targets' orientations.
    """
    problems, checked = [], {}
    for before, move in zip(moves, moves[1:]):
        pair = (id(before), id(move))   # the same pair each time its routine is called: checked once, named each time
        if pair not in checked:
            checked[pair] = _turn_problem(before, move)
        problems += checked[pair]
    return problems


def _turn_problem(before, move) -> list:
    """The reorientation problem of the MoveL ``move`` from ``before``'s target, in a list, or an empty list."""
    first, second = _cut_and_frame(before.target.name), _cut_and_frame(move.target.name)
    if (move.instruction.lower() != "movel" or first is None or second is None or first[0] != second[0]
            or {first[1], second[1]} & set(AIR_TARGETS[1:])):
        return []
    angle = _angle_deg(before.target.rot_wxyz, move.target.rot_wxyz)
    if angle > MAX_CUT_REORIENTATION_DEG:
        return [("reorientation", f"{move.label()}: turns the tool {angle:.4g} deg from {before.target.name}, "
                                  "within one cut; a MoveL within a cut may turn it at most "
                                  f"{MAX_CUT_REORIENTATION_DEG:g} deg")]
    return []


def frame_order_problems(moves: list, plan) -> list:
    """``("plan", message)`` for each plan cut whose frame targets are not moved to once each, in order.

    Cut K of the plan (from 1) has frame targets ``cK_000`` to ``cK_{N-1}``, N its frames; the
    first move out of turn, or the first frame never moved to, is named.
    """
    order = {}
    for move in moves:
        found = _cut_and_frame(move.target.name)
        if found is not None and isinstance(found[1], int):
            order.setdefault(found[0], []).append((found[1], move))
    problems = []
    for k, cut in enumerate(plan.cuts, start=1):
        visited = order.get(k, [])
        for expected, (frame, move) in enumerate(visited):
            if frame != expected:
                problems.append(("plan", f"{move.label()}: moves to frame {frame} of plan cut {cut.id!r} where frame "
                                         f"{expected} is next; each of its {len(cut.frames)} frames must be moved to "
                                         "once, in order"))
                break
        else:
            if len(visited) < len(cut.frames):
                problems.append(("plan", f"frame {len(visited)} of plan cut {cut.id!r} (cut {k}) is never moved to; "
                                         f"each of its {len(cut.frames)} frames must be moved to once, in order"))
    return problems


def _angle_deg(q_wxyz, p_wxyz) -> float:
    """The rotation angle (degrees) from one quaternion's orientation to the other's, both normalised here."""
    q_norm, p_norm = math.sqrt(sum(v * v for v in q_wxyz)), math.sqrt(sum(v * v for v in p_wxyz))
    cosine = abs(sum(float(a) * float(b) for a, b in zip(q_wxyz, p_wxyz))) / (q_norm * p_norm)
    return math.degrees(2.0 * math.acos(min(1.0, cosine)))
