"""A read-back program's tooldata against the gouge ``carve rapid`` writes for its plan.

``carve rapid`` declares ``tGouge`` as ``GougeTool()`` (``write_rapid``'s tool: TCP [0, 0, 210] mm
from the flange, unrolled). Reach and joint limits are checked with the module's own tooldata, so a
module whose TCP was since set to a calibrated tool (ABB's 4-point TCP method) is checked as it will
run: that is no fault. But the robtargets are TCP poses, so a TCP edited by mistake still passes every
pose check while the real gouge's edge would land that far off the plan's frames; the difference is
reported as a note, not refused.
"""

import numpy as np

from robot_model import GougeTool

WRITTEN_TOOL = GougeTool()
"""The gouge carve rapid declares (write_rapid's default; the command line gives it no other)."""
TCP_TOLERANCE_MM, TCP_TOLERANCE_DEG = 0.01, 1e-4
"""How far a tooldata's TCP may sit from the written one and be the same: render writes it to 0.001 mm
and its quaternion to eight decimals."""


def tool_notes(moves: list, written: GougeTool = WRITTEN_TOOL) -> list:
    """One line for each tooldata the moves run with whose TCP frame is not the ``written`` tool's.

    Examples
    --------
    >>> import pinocchio as pin
    >>> from planner.rapid.data import ToolData
    >>> from planner.rapid.reach import Move
    >>> tool = ToolData("tGouge", True, pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.15])), 1.2, (0, 0, 70),
    ...                 "tooldata tGouge (a.mod line 6)")
    >>> print(tool_notes([Move("MoveL", None, tool, None, "a.mod line 9")])[0])  # doctest: +NORMALIZE_WHITESPACE
    tooldata tGouge (a.mod line 6): its TCP is [0, 0, 150] mm and rolled 0 deg, but carve rapid writes the plan's
    gouge at [0, 0, 210] mm and 0 deg: [0, 0, -60] mm (60 mm) and 0 deg apart; reach and joint limits were checked
    with the module's tooldata, so if the gouge on the flange is not calibrated to it, every cut lands that far off
    the plan's frames
    """
    expected_mm = np.asarray(written.tcp_offset_mm, dtype=float)
    notes, seen = [], set()
    for move in moves:
        if move.tool.name.lower() in seen:
            continue
        seen.add(move.tool.name.lower())
        found_mm = np.asarray(move.tool.tframe.translation, dtype=float) * 1000.0
        rotation = move.tool.tframe.rotation
        roll_deg = float(np.degrees(np.arctan2(rotation[1, 0], rotation[0, 0])))
        off_mm = found_mm - expected_mm
        off_deg = abs((roll_deg - written.roll_deg + 180.0) % 360.0 - 180.0)
        if np.linalg.norm(off_mm) <= TCP_TOLERANCE_MM and off_deg <= TCP_TOLERANCE_DEG:
            continue
        notes.append(f"{move.tool.source}: its TCP is {_mm(found_mm)} mm and rolled {_round(roll_deg)} deg, but "
                     f"carve rapid writes the plan's gouge at {_mm(expected_mm)} mm and {_round(written.roll_deg)} "
                     f"deg: {_mm(off_mm)} mm ({_round(float(np.linalg.norm(off_mm)))} mm) and {_round(off_deg)} deg "
                     "apart; reach and joint limits were checked with the module's tooldata, so if the gouge on the "
                     "flange is not calibrated to it, every cut lands that far off the plan's frames")
    return notes


def _round(value: float) -> str:
    return f"{round(value, 3) + 0.0:g}"


def _mm(vector) -> str:
    return "[" + ", ".join(_round(float(v)) for v in vector) + "]"
