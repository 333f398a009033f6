"""From carved geometry back to the toolpath that carved it: the paper's third mode.

``reconstruct`` finds a heightfield's grooves (``valleys``, ``chains``, ``grooves``), measures
them across (``profile``), recovers each cut's commands with the inverse net (``recover``) and
writes them as a plan (``toolpath``); ``round_trip`` carves known cuts on the virtual workshop
to judge it.
"""

from planner.reconstruct.grooves import Groove, GrooveDetection, GrooveSettings, detect_grooves
from planner.reconstruct.toolpath import Reconstruction, ReconstructionSettings, reconstruct

__all__ = ["Groove", "GrooveDetection", "GrooveSettings", "Reconstruction", "ReconstructionSettings",
           "detect_grooves", "reconstruct"]
