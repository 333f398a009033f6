"""The passes of a panel: roughing layers that leave stock, then finishing passes that take it.

A carver roughs a relief out in even layers, stopping short of the final surface by a little
stock, and then takes that stock off in one light, close-spaced finishing pass. The plan does
the same, for two reasons the nets give it:

- Roughing cuts are the deepest and the least certain: whatever they carve differently from
  the nets' prediction lands in the stock, not below the target, so long as the error is less
  than the stock (the finishing allowance).
- The robot guides each finishing frame's edge to its planned depth below the board's top, not
  below the surface it meets; a roughing layer that came out a little deep or shallow meets a
  finishing cut aimed at the same absolute depth, so the finishing pass corrects what the
  roughing left (the chip is thinner or thicker, the floor is where it was aimed).

The finishing allowance is at least a little over the shallowest cut the nets trust (a cut
shallower than any in the training data is never planned), and the finishing pass runs its
strokes close enough for the gouge's round section to leave ridges no higher than a set scallop.
"""

import math
from dataclasses import dataclass, replace

import numpy as np

from planner.errors import PlannerError
from robot_model.gouge import MIN_WIDTH_MM, Gouge
from robot_model.tolerances import TOLERANCES
from targets.heightfield import Heightfield
from targets.layout import LayoutSettings

ROUGHING, FINISHING = "roughing", "finishing"
MIN_CUT_FLOOR_MM = MIN_WIDTH_MM
"""The least ``min_cut_mm`` accepted (mm): as long as the narrowest carving gouge is wide
(``robot_model.gouge.MIN_WIDTH_MM``, 1 mm). A gouge's edge leaves the wood as it enters on a cut
shorter than the edge is wide, which takes a nick, not a chip, whatever the gouge; so a shorter
minimum is a length in metres (0.015 for 15 mm) or a slip, not a setting."""
MIN_FINISH_ALLOWANCE_MM = TOLERANCES.removal_depth_mm
"""The least ``finish_allowance_mm`` accepted (mm), whichever the planner: the depth a cut must reach to
remove material a scan resolves (``TOLERANCES.removal_depth_mm``, 0.2 mm; the workshop labels a shallower
cut ``material_removal`` 0). Thinner stock leaves the finishing pass no chip to take, and hides none of a
roughing layer's error; a smaller value is an allowance in metres (0.0008 for 0.8 mm), not a setting."""

MIN_FINISH_SCALLOP_MM = 0.02
"""The least ``finish_scallop_mm`` accepted (mm): the IRB 1600's position repeatability (0.02 mm, its data
sheet; docs/robot.md, "Repeatability"). The robot places neighbouring finishing strokes no closer to where
they are aimed than that, so a lower ridge is none it can leave, only ever closer strokes (1.3 mm apart at
0.02 mm for the 20 mm sweep 9, 0.04 mm at 0.00002 mm); a smaller value is a height in metres (0.00015 for
0.15 mm), not a setting."""


@dataclass(frozen=True)
class PassSettings:
    """How a panel is split into roughing and finishing passes.

    Attributes
    ----------
    finish_allowance_mm : float
        Stock the roughing passes leave above the target for the finishing pass (mm); at least
        ``MIN_FINISH_ALLOWANCE_MM`` (0.2 mm), and raised to ``trusted_margin_mm`` over the
        shallowest cut the nets trust when that is more.
    trusted_margin_mm : float
        How far over the shallowest trusted cut the allowance is kept at least (mm).
    finish_scallop_mm : float
        Height of the ridge the gouge's round section may leave between neighbouring finishing
        strokes (mm); sets the finishing stepover. At least ``MIN_FINISH_SCALLOP_MM`` (0.02 mm, the
        robot's position repeatability).
    min_cut_mm : float
        The shortest cut planned (mm). A gouge enters the wood over a few millimetres
        (``depth / tan(tool angle)``: 4 mm for 2 mm at 26 deg) and breaks the chip off as it
        leaves; a cut shorter than about three frames is a plunge at the cutting feed, not a
        cut, and is left out (the plan's notes say so). At least ``MIN_CUT_FLOOR_MM`` (1 mm, the
        narrowest gouge's width): no gouge takes a shorter chip.
    """

    finish_allowance_mm: float = 0.8
    trusted_margin_mm: float = 0.2
    finish_scallop_mm: float = 0.15
    min_cut_mm: float = 15.0

    def __post_init__(self):
        for name in ("finish_allowance_mm", "finish_scallop_mm", "min_cut_mm"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise PlannerError(f"pass setting {name} is {value!r}; it must be a finite number > 0 mm")
        if self.finish_allowance_mm < MIN_FINISH_ALLOWANCE_MM:
            raise PlannerError(f"pass setting finish_allowance_mm is {self.finish_allowance_mm!r} mm; it must be >= "
                               f"{MIN_FINISH_ALLOWANCE_MM:g} mm, the depth a cut must reach to remove material a scan "
                               "resolves: thinner stock leaves the finishing pass no chip (an allowance in metres?)")
        if self.finish_scallop_mm < MIN_FINISH_SCALLOP_MM:
            raise PlannerError(f"pass setting finish_scallop_mm is {self.finish_scallop_mm!r} mm; it must be >= "
                               f"{MIN_FINISH_SCALLOP_MM:g} mm, the robot's position repeatability: it leaves no lower "
                               "ridge between strokes (a height in metres?)")
        if self.min_cut_mm < MIN_CUT_FLOOR_MM:
            raise PlannerError(f"pass setting min_cut_mm is {self.min_cut_mm!r} mm; it must be >= "
                               f"{MIN_CUT_FLOOR_MM:g} mm, as long as the narrowest carving gouge is wide: no gouge takes "
                               "a shorter chip (a length in metres?)")
        if not (math.isfinite(self.trusted_margin_mm) and self.trusted_margin_mm >= 0):
            raise PlannerError(f"pass setting trusted_margin_mm is {self.trusted_margin_mm!r}; it must be >= 0 mm")


@dataclass(frozen=True)
class PanelPass:
    """One pass of a panel: what it carves towards and how its strokes are laid out.

    Attributes
    ----------
    index : int
    kind : str
        ``"roughing"`` (remove the most without cutting into the stock) or ``"finishing"``
        (follow the target).
    aim : Heightfield
        The surface the pass carves towards: the target less the allowance when roughing.
    layout : LayoutSettings
    """

    index: int
    kind: str
    aim: Heightfield
    layout: LayoutSettings


def finish_allowance_mm(settings: PassSettings, shallowest_trusted_mm: float) -> float:
    """The stock roughing leaves: the setting, or just over the shallowest trusted cut if more."""
    return max(settings.finish_allowance_mm, shallowest_trusted_mm + settings.trusted_margin_mm)


def schedule(target: Heightfield, layout: LayoutSettings, settings: PassSettings, gouge: Gouge,
             shallowest_trusted_mm: float = 0.0, clean_up_passes: int = 1) -> list:
    """The passes of ``target``: even roughing layers down to the allowance, then finishing.

    The roughing layers share the depth to be roughed equally, none deeper than
    ``layout.max_cut_mm``; where the target is shallower than the allowance the finishing pass
    alone carves it. After the finishing pass, ``clean_up_passes`` more finishing passes take
    what the earlier ones are expected to have left (their strokes offset by half a stepover).

    Examples
    --------
    >>> from targets.patterns import pattern
    >>> from robot_model.gouge import DEFAULT_GOUGE
    >>> passes = schedule(pattern("flutes", pixel_mm=2.0), LayoutSettings(), PassSettings(), DEFAULT_GOUGE)
    >>> [(p.kind, round(p.layout.max_cut_mm, 2)) for p in passes]
    [('roughing', 2.15), ('finishing', 2.5), ('finishing', 2.5)]
    """
    allowance = finish_allowance_mm(settings, shallowest_trusted_mm)
    layout = replace(layout, min_cut_mm=settings.min_cut_mm)   # form-following pieces are held to it too
    rough_depth = target.max_depth_mm - allowance
    layers = math.ceil(rough_depth / layout.max_cut_mm - 1e-9) if rough_depth > layout.tolerance_mm else 0
    passes = []
    if layers:
        aim = target.with_depth(np.maximum(target.depth_mm - allowance, 0.0))
        roughing = _with_stepover(layout, rough_depth / layers, _stepover_mm(layout, gouge), gouge)
        passes += [PanelPass(k, ROUGHING, aim, roughing) for k in range(layers)]
    finishing = _with_stepover(layout, layout.max_cut_mm, finishing_stepover_mm(gouge, settings.finish_scallop_mm,
                                                                                 _stepover_mm(layout, gouge)), gouge)
    passes += [PanelPass(layers + k, FINISHING, target, finishing) for k in range(1 + clean_up_passes)]
    return passes[:layout.max_passes]


def finishing_stepover_mm(gouge: Gouge, scallop_mm: float, roughing_stepover_mm: float) -> float:
    """The distance between finishing strokes at which the round section leaves a ridge of ``scallop_mm``.

    Two cuts of a gouge of radius R a distance d apart leave a ridge R - sqrt(R^2 - (d/2)^2) high,
    so d = 2 sqrt(R^2 - (R - h)^2); never wider than the roughing stepover.

    Examples
    --------
    >>> from robot_model.gouge import DEFAULT_GOUGE
    >>> round(finishing_stepover_mm(DEFAULT_GOUGE, 0.15, 8.0), 2)
    3.45
    """
    radius = gouge.radius_mm
    h = min(scallop_mm, radius)
    return float(min(2.0 * math.sqrt(radius**2 - (radius - h) ** 2), roughing_stepover_mm))


def _stepover_mm(layout: LayoutSettings, gouge: Gouge) -> float:
    return layout.stepover_ratio * float(gouge.width_at_depth(layout.max_cut_mm))


def _with_stepover(layout: LayoutSettings, max_cut_mm: float, stepover_mm: float, gouge: Gouge) -> LayoutSettings:
    """The layout with its layer set and its stepover kept at ``stepover_mm`` (the layout sizes the
    stepover as a ratio of the gouge's chord at the layer's depth)."""
    return replace(layout, max_cut_mm=float(max_cut_mm),
                   stepover_ratio=float(stepover_mm / float(gouge.width_at_depth(max_cut_mm))))
