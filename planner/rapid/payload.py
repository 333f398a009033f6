"""A tool's load against the robot that carries it: no heavier than its rated payload, its weight near the flange.

The controller plans every move's torques from the tooldata's load (``[mass, cog, aom, ix, iy, iz]``);
a load it cannot carry is a tool the arm would overload, or a tooldata mistyped.
"""

import math

from robot_model.tool import MAX_COG_MM

PAYLOAD_KG = {"irb1600-10-1.45": 10.0, "irb1600-6-1.2": 6.0}
"""Each variant's rated payload, tool included (kg): ABB, *Product specification IRB 1600*, handling
capacity (IRB 1600-10/1.45: 10 kg; IRB 1600-6/1.2: 6 kg). ``robot_model.irb1600.VARIANTS`` holds no payload."""
MIN_TOOL_MASS_KG = 0.01
"""The lightest load a tooldata may give (kg): a plausibility bound. A carving gouge's blade alone weighs
more than 50 g, and the tool carve rapid writes (gouge and holder) 1.2 kg; a load of 1e-30 kg is a tooldata
mistyped, and the controller would plan every move's torques without the tool's weight."""
MAX_TOOL_COG_MM = MAX_COG_MM
"""How far from the flange a tool's centre of gravity may be (mm): ``robot_model.tool.MAX_COG_MM``, the bound a
``GougeTool`` is held to, so that a tool the API takes is one check-rapid passes."""


def load_problem(robot_name: str, mass_kg: float, cog_mm) -> str | None:
    """Why a load of ``mass_kg`` with its centre of gravity at ``cog_mm`` (3 numbers, the flange frame)
    is not one ``robot_name`` carries, or None when it may be. A variant with no rated payload here is
    held to the centre of gravity's bound alone.

    Examples
    --------
    >>> load_problem("irb1600-6-1.2", 1.2, (0.0, 0.0, 70.0)) is None
    True
    >>> load_problem("irb1600-6-1.2", 8.0, (0.0, 0.0, 70.0))
    "the load's mass is 8 kg, over the 6 kg rated payload of an irb1600-6-1.2 (ABB's product specification)"
    """
    if mass_kg < MIN_TOOL_MASS_KG:
        return (f"the load's mass is {mass_kg:g} kg, under the {MIN_TOOL_MASS_KG:g} kg any carving tool weighs (a "
                "plausibility bound: the gouge and holder carve rapid writes weigh 1.2 kg)")
    payload_kg = PAYLOAD_KG.get(robot_name)
    if payload_kg is not None and mass_kg > payload_kg:
        return (f"the load's mass is {mass_kg:g} kg, over the {payload_kg:g} kg rated payload of an {robot_name} "
                "(ABB's product specification)")
    distance_mm = math.sqrt(sum(float(v) ** 2 for v in cog_mm))
    if distance_mm > MAX_TOOL_COG_MM:
        cog = ", ".join(f"{float(v):g}" for v in cog_mm)
        return (f"the load's centre of gravity [{cog}] mm is {distance_mm:g} mm from the flange; it must be within "
                f"{MAX_TOOL_COG_MM:g} mm (a plausibility bound: ABB's load diagram allows less the farther out it "
                "lies)")
    return None
