"""How far a carved surface is from its target: the figures a plan is judged by.

Figures over the whole board are diluted by the untouched wood around the target (a small
relief on a large board scores a small RMSE whatever its carving); the ``region_`` figures are
taken over the target region alone, the pixels the target carves deeper than
``REGION_TOLERANCE_MM``.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from robot_model.values import finite_number
from targets.errors import TargetError
from targets.heightfield import Heightfield

REACHED_MM = 0.05
"""Removal below which a pixel counts as untouched, for coverage (well under a scan's resolution)."""

REGION_TOLERANCE_MM = 0.1
"""Target depth beyond which a pixel belongs to the target region (mm): below it the target
leaves the board as it is, give or take the rounding of a heightmap or a sampled mesh."""

WITHIN_MM = 0.5
"""Half-width of the band around the target within which a pixel of the region counts as carved
to it (mm)."""


@dataclass(frozen=True)
class SurfaceError:
    """A carved heightfield against its target, over the board and over the target region.

    Attributes
    ----------
    rmse_mm, mae_mm : float
        Root-mean-square and mean absolute difference of removal depth.
    max_overcut_mm : float
        Largest depth carved below the target (0 if none).
    max_undercut_mm : float
        Largest depth of wood left above the target (0 if none).
    removed_volume_mm3, target_volume_mm3 : float
    coverage : float
        Share, 0 to 1, of the pixels that need removal (target deeper than ``REACHED_MM``)
        that the carving reached (carved deeper than ``REACHED_MM``); 1 if none need removal.
    region_rmse_mm, region_mae_mm : float
        RMSE and MAE of removal depth over the target region alone: the pixels where the
        target is deeper than ``region_tolerance_mm``. 0 for an empty region.
    region_pixels : int
    region_area_mm2 : float
        The region's size in pixels and in mm².
    region_within_fraction : float
        Share, 0 to 1, of the region carved to within ±``band_mm`` of the target (1 for an
        empty region).
    region_short_fraction, region_over_fraction : float
        Share of the region left more than ``band_mm`` short of the target (wood left), and
        carved more than ``band_mm`` below it (overcut); with the within share they sum to 1.
    region_max_overcut_mm : float
        Largest depth carved below the target inside the region (0 if none).
    region_tolerance_mm, band_mm : float
        The settings these figures were taken with.
    """

    rmse_mm: float
    mae_mm: float
    max_overcut_mm: float
    max_undercut_mm: float
    removed_volume_mm3: float
    target_volume_mm3: float
    coverage: float
    region_rmse_mm: float
    region_mae_mm: float
    region_pixels: int
    region_area_mm2: float
    region_within_fraction: float
    region_short_fraction: float
    region_over_fraction: float
    region_max_overcut_mm: float
    region_tolerance_mm: float
    band_mm: float

    def to_dict(self) -> dict:
        return asdict(self)


def target_region(target: Heightfield, region_tolerance_mm: float = REGION_TOLERANCE_MM) -> np.ndarray:
    """The pixels the target carves deeper than ``region_tolerance_mm``: bool, shape of the grid."""
    _check_setting("region_tolerance_mm", region_tolerance_mm)
    return target.depth_mm > region_tolerance_mm


def surface_error(carved: Heightfield, target: Heightfield, region_tolerance_mm: float = REGION_TOLERANCE_MM,
                  band_mm: float = WITHIN_MM) -> SurfaceError:
    """Compare two heightfields on the same grid, over the board and over the target region.

    Parameters
    ----------
    carved, target : Heightfield
        On one grid.
    region_tolerance_mm : float
        Target depth beyond which a pixel is in the target region (mm, >= 0).
    band_mm : float
        Half-width of the band around the target that counts as carved to it (mm, >= 0).

    Examples
    --------
    >>> import numpy as np
    >>> from targets.board import Board
    >>> target = Heightfield(np.full((2, 2), 2.0), 1.0, Board(2, 2, 10))
    >>> err = surface_error(target.with_depth(np.array([[2.0, 2.5], [1.0, 2.0]])), target)
    >>> err.max_overcut_mm, err.max_undercut_mm, err.mae_mm
    (0.5, 1.0, 0.375)
    >>> err.region_pixels, err.region_within_fraction, err.region_short_fraction, err.region_over_fraction
    (4, 0.75, 0.25, 0.0)
    """
    if carved.shape != target.shape or abs(carved.pixel_mm - target.pixel_mm) > 1e-9:
        raise TargetError(f"the carved heightfield ({carved.shape} pixels of {carved.pixel_mm:g} mm) and the target "
                          f"({target.shape} of {target.pixel_mm:g} mm) must share one grid")
    _check_setting("band_mm", band_mm)
    difference = carved.depth_mm - target.depth_mm
    needs = target.depth_mm > REACHED_MM
    reached = carved.depth_mm > REACHED_MM
    region = target_region(target, region_tolerance_mm)
    inside = difference[region]
    share = lambda values, empty=0.0: float(np.mean(values)) if inside.size else empty
    return SurfaceError(
        rmse_mm=float(np.sqrt(np.mean(difference**2))),
        mae_mm=float(np.mean(np.abs(difference))),
        max_overcut_mm=float(max(difference.max(), 0.0)),
        max_undercut_mm=float(max(-difference.min(), 0.0)),
        removed_volume_mm3=carved.volume_mm3,
        target_volume_mm3=target.volume_mm3,
        coverage=float(np.mean(reached[needs])) if needs.any() else 1.0,
        region_rmse_mm=math.sqrt(share(inside**2)),
        region_mae_mm=share(np.abs(inside)),
        region_pixels=int(inside.size),
        region_area_mm2=float(inside.size * target.pixel_mm**2),
        region_within_fraction=share(np.abs(inside) <= band_mm, empty=1.0),
        region_short_fraction=share(inside < -band_mm),
        region_over_fraction=share(inside > band_mm),
        region_max_overcut_mm=float(max(inside.max(), 0.0)) if inside.size else 0.0,
        region_tolerance_mm=float(region_tolerance_mm),
        band_mm=float(band_mm),
    )


def region_rmse_mm(a: Heightfield, b: Heightfield, target: Heightfield,
                   region_tolerance_mm: float = REGION_TOLERANCE_MM) -> float:
    """RMSE between two surfaces (mm) over ``target``'s region; 0 for an empty region.

    Examples
    --------
    >>> from targets.board import Board
    >>> target = Heightfield(np.array([[1.0, 0.0]]), 1.0, Board(2, 1, 10))
    >>> region_rmse_mm(target.with_depth(np.array([[0.5, 5.0]])), target.with_depth(np.array([[1.0, 0.0]])), target)
    0.5
    """
    if not a.shape == b.shape == target.shape:
        raise TargetError(f"surfaces of {a.shape} and {b.shape} pixels cannot be compared over a target of "
                          f"{target.shape}; they must share one grid")
    gap = (a.depth_mm - b.depth_mm)[target_region(target, region_tolerance_mm)]
    return float(np.sqrt(np.mean(gap**2))) if gap.size else 0.0


def _check_setting(name, value):
    if finite_number(value, name, TargetError, "a finite number >= 0 mm") < 0:
        raise TargetError(f"{name} is {value!r}; it must be a finite number >= 0 mm")
