"""The gouge as a robot tool: where its cutting point sits on the flange, and what it weighs.

The tool centre point (TCP) is the lowest point of the gouge's edge, the point whose depth below
the board's top a plan commands. The TCP frame:

- z along the shaft, pointing out of the tool, from the holder towards the edge (into the wood);
- x perpendicular to the shaft, out of the flute (the concave, chip-carrying face): with the shaft
  in the cut's vertical plane, x points up and forwards, along the cut direction when upright;
- y = z x x, to the right of the cut direction seen from above.

The gouge is clamped coaxially with the flange, flute facing the flange's x axis, so the TCP
frame is the flange frame ``tool0`` shifted along its z axis and, if the holder turns the blade,
rolled about it. Offsets, mass and centre of gravity are assumptions of this project until the
tool is calibrated (ABB's 4-point TCP method) and weighed (``LoadIdentify``); docs/robot.md says so.
"""

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robot_model.errors import RobotModelError
from robot_model.gouge import DEFAULT_GOUGE, Gouge
from robot_model.values import finite_number, number_vector, of_type, shown

MAX_MASS_KG = 10.0
"""Heaviest tool accepted (kg): the IRB 1600-10's rated payload, 10 kg, tool included (ABB's IRB 1600
data sheet, docs/robot.md [DS]; the 6 kg variant's own limit is checked where RAPID is written,
``planner.rapid.payload``). A heavier tool is a mass in grams (1200 for 1.2 kg)."""
MAX_COG_MM = 1000.0
"""Farthest a tool's centre of gravity may lie from the flange (mm), the bound ``carve check-rapid`` also holds a
tooldata's load to (``planner.rapid.payload`` reads it from here). A plausibility bound, not ABB's load diagram, which allows less payload the
farther out the centre of gravity lies: a metre out is over two thirds of the longer arm's 1.45 m reach, far
beyond any tool the arm carries, so a centre of gravity there is a length in another unit (50 m: metres read
as mm) or mistyped."""


@dataclass(frozen=True)
class GougeTool:
    """A gouge in its holder on the robot's flange.

    Parameters
    ----------
    gouge : Gouge
        The blade's edge geometry.
    tcp_offset_mm : tuple of 3 floats
        The edge's lowest point in the flange frame ``tool0`` (mm). The default, 210 mm along
        z, is a 60 mm holder plus 150 mm of blade standing out of it. Its length must be at least
        the gouge's width: the edge is the tip of a blade standing out of a holder wider than it,
        and with less blade out than the edge is wide the holder and flange would enter the groove
        the edge cuts, whatever the tool angle (a sweep's wings reach at most half its width
        deep). A shorter offset is a length in metres (0.21 for 210 mm), not a tool.
    roll_deg : float
        Rotation of the TCP frame about the flange's z axis (degrees): how far the holder turns
        the flute away from the flange's x axis.
    mass_kg : float
        Holder and gouge together (kg), for RAPID's ``tooldata`` load.
    cog_mm : tuple of 3 floats
        Their centre of gravity in the flange frame (mm).

    Examples
    --------
    >>> tool = GougeTool()
    >>> [round(float(v) * 1000, 1) for v in tool.flange_to_tcp().translation]
    [0.0, 0.0, 210.0]
    >>> tool.tcp_quaternion_wxyz
    (1.0, 0.0, 0.0, 0.0)
    """

    gouge: Gouge = DEFAULT_GOUGE
    tcp_offset_mm: tuple = (0.0, 0.0, 210.0)
    roll_deg: float = 0.0
    mass_kg: float = 1.2
    cog_mm: tuple = (0.0, 0.0, 70.0)

    def __post_init__(self):
        of_type(self.gouge, Gouge, "tool gouge", RobotModelError, "a robot_model.Gouge")
        for name in ("tcp_offset_mm", "cog_mm"):
            number_vector(getattr(self, name), f"tool {name}", RobotModelError, 3, "3 finite numbers (mm)")
        cog_mm = float(np.linalg.norm(np.asarray(self.cog_mm, dtype=float)))
        if cog_mm > MAX_COG_MM:
            raise RobotModelError(f"tool cog_mm is {tuple(float(v) for v in self.cog_mm)}, {cog_mm:g} mm from the "
                                  f"flange; it must be within {MAX_COG_MM:g} mm of it (a plausibility bound: ABB's load "
                                  "diagram allows less payload the farther out it lies, and the 1.45 m arm carries no "
                                  "tool a metre long)")
        reach_mm = float(np.linalg.norm(np.asarray(self.tcp_offset_mm, dtype=float)))
        if reach_mm < self.gouge.width_mm:
            shown_mm = tuple(float(v) for v in self.tcp_offset_mm)
            raise RobotModelError(f"tool tcp_offset_mm is {shown_mm}, {reach_mm:g} mm from the flange; it must be at "
                                  f"least {self.gouge.width_mm:g} mm from it, the width of its gouge "
                                  f"{shown(self.gouge.name)}: with less blade out of the holder than the edge is "
                                  "wide, the holder would enter the groove the edge cuts (an offset in metres?)")
        finite_number(self.roll_deg, "tool roll_deg", RobotModelError, "a finite number (degrees)")
        heaviest = f"<= {MAX_MASS_KG:g} kg, the IRB 1600-10's rated payload"
        if not 0 < finite_number(self.mass_kg, "tool mass_kg", RobotModelError, f"a finite number > 0 and {heaviest}") \
                <= MAX_MASS_KG:
            raise RobotModelError(f"tool mass_kg is {self.mass_kg!r}; it must be > 0 and {heaviest} (a mass in grams?)")

    def flange_to_tcp(self) -> pin.SE3:
        """Pose of the TCP frame in the flange frame ``tool0`` (metres)."""
        rotation = pin.utils.rotate("z", float(np.radians(self.roll_deg)))
        return pin.SE3(rotation, np.asarray(self.tcp_offset_mm, dtype=float) / 1000.0)

    @property
    def tcp_quaternion_wxyz(self) -> tuple:
        """Orientation of the TCP frame in the flange frame, as RAPID's ``[q1, q2, q3, q4]``."""
        half = np.radians(self.roll_deg) / 2.0
        return (float(np.cos(half)), 0.0, 0.0, float(np.sin(half)))

    def tooldata(self) -> dict:
        """The fields of RAPID's ``tooldata`` (mm, kg): the TCP frame and the load.

        The load's axes of moment are the flange's and its inertias are left at 0, which the
        controller reads as a point mass; run ``LoadIdentify`` on the real tool.
        """
        return {"robhold": True, "trans_mm": tuple(float(v) for v in self.tcp_offset_mm),
                "rot_wxyz": self.tcp_quaternion_wxyz, "mass_kg": float(self.mass_kg),
                "cog_mm": tuple(float(v) for v in self.cog_mm), "aom_wxyz": (1.0, 0.0, 0.0, 0.0),
                "inertia_kgm2": (0.0, 0.0, 0.0)}
