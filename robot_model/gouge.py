"""The carving gouge: its edge profile and the chip cross-section it cuts.

A gouge's edge is modelled as a circular arc of radius ``radius_mm`` whose chord is the
tool's ``width_mm``. On the Sheffield and continental sweep lists a No. 9 sweep is a
semicircle (Pye 2002, *Woodcarving Tools, Materials & Equipment*), so the project's default,
a 20 mm sweep-9 gouge (the paper's Stubai 9/20), has a radius of 10 mm. A flatter sweep has a
larger radius for the same width; its wings then sit only ``wing_depth_mm`` above the edge's
lowest point.

Cut to a depth ``d`` below the surface (measured at the edge's lowest point), the edge leaves
a groove whose cross-section is the circular segment of height ``d``:

    width  = 2 sqrt(2 R d - d^2)
    area   = R^2 acos((R - d) / R) - (R - d) sqrt(2 R d - d^2)
    edge   = 2 R acos((R - d) / R)           (arc length of edge inside the wood)

Deeper than the wings the tool is buried: the groove is as wide as the tool, and the chip adds
a rectangle of the tool's width above the full segment.
"""

import math
import re
from dataclasses import dataclass

import numpy as np

from robot_model.errors import RobotModelError
from robot_model.values import finite_number, of_type, real_array, shown

MAX_WIDTH_MM = 100.0
"""Widest gouge accepted (mm): carving gouges are at most about 60 mm wide, so a plan's tool beyond
this is a mistake of units or of the file, not a tool (and its force limit would overflow)."""
_G = r"([0-9]+(?:\.[0-9]+)?(?:e[+-][0-9]+)?)"   # a number as the format spec "g" writes it
MIN_WIDTH_MM = 1.0
"""Narrowest gouge accepted (mm): carving gouges and veiners start at about 1 mm wide, so a narrower
one is a width given in metres (0.02 for 20 mm), not a tool."""
NAME_DIGITS_REL = 1e-5
"""How closely a size a gouge's name states (written with 6 significant digits, the format spec "g")
must match the gouge's own."""
#: The names ``sweep9`` and ``of_size`` give, which state the gouge's size: ``gouge-9-W`` and ``gouge-W-rR``.
SIZED_NAMES = (re.compile(f"gouge-9-{_G}"), re.compile(f"gouge-{_G}-r{_G}"))


@dataclass(frozen=True)
class Gouge:
    """A gouge with a circular-arc edge.

    Parameters
    ----------
    name : str
        Identifier written into plans and datasets (``tool`` column), e.g. ``gouge-9-20``.
    width_mm : float
        Chord of the edge, wing to wing (mm).
    radius_mm : float
        Radius of the edge's arc (mm); at least ``width_mm / 2`` (a semicircle).
    bevel_deg : float
        Wedge angle between the flute (rake face) and the ground bevel (degrees). The edge only
        bites when the tool angle exceeds it (positive clearance).
    force_limit_n : float
        Resultant cutting force above which the cut stalls and the edge or its holder is at
        risk (N). An assumption of this project, not a maker's rating: see docs/workshop.md.

    Examples
    --------
    >>> gouge = Gouge()
    >>> round(float(gouge.width_at_depth(10.0)), 6)
    20.0
    >>> round(float(gouge.section_area_mm2(10.0)), 3)   # a half disc of radius 10 mm
    157.08
    """

    name: str = "gouge-9-20"
    width_mm: float = 20.0
    radius_mm: float = 10.0
    bevel_deg: float = 20.0
    force_limit_n: float = 250.0

    def __post_init__(self):
        of_type(self.name, str, "gouge name", RobotModelError, "a str, e.g. 'gouge-9-20'")
        # The width first: the force limit of_size derives from it is only as sound as the width.
        finite_number(self.width_mm, "gouge width_mm", RobotModelError, f"a finite number >= {MIN_WIDTH_MM:g} mm")
        if self.width_mm < MIN_WIDTH_MM:
            raise RobotModelError(f"gouge width_mm is {self.width_mm}; it must be >= {MIN_WIDTH_MM:g} mm, as wide as "
                                  "the narrowest carving gouge (a width in metres?)")
        if self.width_mm > MAX_WIDTH_MM:
            raise RobotModelError(f"gouge width_mm is {self.width_mm}; it must be <= {MAX_WIDTH_MM:g} mm, wider "
                                  "than any carving gouge")
        for field, must in (("radius_mm", "a finite number >= width_mm / 2"),
                            ("bevel_deg", "a finite number in [5, 45] degrees"), ("force_limit_n", "a finite number > 0 N")):
            finite_number(getattr(self, field), f"gouge {field}", RobotModelError, must)
        if not np.isfinite(self.radius_mm) or self.radius_mm < self.width_mm / 2:
            raise RobotModelError(
                f"gouge radius_mm is {self.radius_mm}; it must be >= width_mm / 2 = "
                f"{self.width_mm / 2} mm (an arc cannot be narrower than a semicircle)"
            )
        if not 5.0 <= self.bevel_deg <= 45.0:
            raise RobotModelError(f"gouge bevel_deg is {self.bevel_deg}; it must be in [5, 45] degrees")
        if not np.isfinite(self.force_limit_n) or self.force_limit_n <= 0:
            raise RobotModelError(f"gouge force_limit_n is {self.force_limit_n}; it must be > 0 N")
        stated = misstated_size(self.name, self.width_mm, self.radius_mm)
        if stated is not None:
            raise RobotModelError(f"gouge name is {shown(self.name)}, a gouge {stated[0]:g} mm wide of radius "
                                  f"{stated[1]:g} mm, but its width_mm is {self.width_mm!r} and radius_mm "
                                  f"{self.radius_mm!r}; a gouge's name must state its size (or name it otherwise)")

    @classmethod
    def of_size(cls, width_mm: float, radius_mm: float, name: str | None = None, **overrides) -> "Gouge":
        """A gouge of another size, its force limit scaled from the default gouge's.

        The limit scales with the square of the width, as the bending strength of a blade of
        similar proportions does (section modulus ~ width x thickness^2, the thickness
        growing with the width).
        """
        # In numpy an absurd width squares to inf, not to an OverflowError, and __post_init__ refuses the width.
        with np.errstate(over="ignore"):
            scale = np.square(np.float64(width_mm) / DEFAULT_GOUGE.width_mm)
        fields = dict(
            name=name or f"gouge-{width_mm:g}-r{radius_mm:g}",
            width_mm=float(width_mm),
            radius_mm=float(radius_mm),
            force_limit_n=float(DEFAULT_GOUGE.force_limit_n * scale),
        )
        fields.update(overrides)
        return cls(**fields)

    @classmethod
    def sweep9(cls, width_mm: float, **overrides) -> "Gouge":
        """A semicircular (No. 9) gouge of the given width."""
        return cls.of_size(width_mm, width_mm / 2, name=f"gouge-9-{width_mm:g}", **overrides)

    @property
    def wing_depth_mm(self) -> float:
        """Depth at which the wings reach the surface: the arc's sagitta (mm)."""
        r, half = self.radius_mm, self.width_mm / 2
        return r - float(np.sqrt(max(r * r - half * half, 0.0)))

    def width_at_depth(self, depth_mm):
        """Groove width at the surface for an edge at ``depth_mm`` (mm), same shape as the input."""
        depth = self._depths(depth_mm)
        d = self._clipped(depth)
        r = self.radius_mm
        chord = 2.0 * np.sqrt(np.maximum(2.0 * r * d - d * d, 0.0))
        return np.where(depth > self.wing_depth_mm, self.width_mm, chord)

    def section_area_mm2(self, depth_mm):
        """Chip cross-section area for an edge at ``depth_mm`` (mm^2), same shape as the input."""
        depth = np.maximum(self._depths(depth_mm), 0.0)
        d = self._clipped(depth)
        r = self.radius_mm
        segment = r * r * np.arccos((r - d) / r) - (r - d) * np.sqrt(np.maximum(2.0 * r * d - d * d, 0.0))
        buried = np.maximum(depth - self.wing_depth_mm, 0.0)
        return segment + self.width_mm * buried

    def engaged_edge_mm(self, depth_mm):
        """Arc length of the edge below the surface for an edge at ``depth_mm`` (mm)."""
        d = self._clipped(self._depths(depth_mm))
        r = self.radius_mm
        return 2.0 * r * np.arccos((r - d) / r)

    @staticmethod
    def _depths(depth_mm) -> np.ndarray:
        """``depth_mm`` as a float array; RobotModelError for one that is not numbers, or not finite (a NaN
        depth would come back as a NaN width, area or edge, and go on into a plan or a dataset unseen)."""
        depth = real_array(depth_mm, "gouge depth_mm", RobotModelError, "a number or an array of numbers (mm)")
        bad = np.flatnonzero(~np.isfinite(depth))
        if bad.size:
            where = "".join(f"[{int(k)}]" for k in np.unravel_index(bad[0], depth.shape))
            raise RobotModelError(f"gouge depth_mm{where} is {depth.flat[bad[0]]}; it must be a finite number (mm)")
        return depth

    def _clipped(self, depth_mm):
        """Depth limited to the arc (0 to the wing depth), where the segment formulas hold."""
        return np.clip(np.asarray(depth_mm, dtype=float), 0.0, self.wing_depth_mm)


def size_in_name(name: str) -> tuple | None:
    """``(width_mm, radius_mm)`` that a name of `Gouge.sweep9` or `Gouge.of_size` states, or None for
    another name (which states no size).

    Examples
    --------
    >>> size_in_name("gouge-9-20"), size_in_name(Gouge.of_size(12.5, 30.0).name), size_in_name("my gouge")
    ((20.0, 10.0), (12.5, 30.0), None)
    """
    sweep, sized = (pattern.fullmatch(name) for pattern in SIZED_NAMES)
    if sweep:
        return float(sweep[1]), float(sweep[1]) / 2
    return (float(sized[1]), float(sized[2])) if sized else None


def misstated_size(name: str, width_mm, radius_mm) -> tuple | None:
    """The ``(width_mm, radius_mm)`` that ``name`` states where they are not the gouge's own (within
    :data:`NAME_DIGITS_REL`), else None: the rule of `Gouge` and of the plan reader alike.

    Examples
    --------
    >>> misstated_size("gouge-9-30", 20.0, 10.0), misstated_size("gouge-9-20", 20.0, 10.0), misstated_size("g", 1, 9)
    ((30.0, 15.0), None, None)
    """
    stated = size_in_name(name)
    if stated is None or all(math.isclose(own, size, rel_tol=NAME_DIGITS_REL)
                             for own, size in zip((width_mm, radius_mm), stated)):
        return None
    return stated


DEFAULT_GOUGE = Gouge()
"""The paper's tool: a 20 mm sweep-9 gouge (Stubai 9/20), radius 10 mm."""
