"""A heightfield of removal depth over the board's top surface (contract 3)."""

from dataclasses import dataclass

import numpy as np

from robot_model.values import finite_number, of_type, real_array
from targets.board import BOARD_FLOOR_MM, Board
from targets.errors import TargetError

MAX_CELLS = 25_000_000
MIN_PIXEL_MM, MAX_PIXEL_MM = 0.01, 50.0
"""A pixel finer than 10 um is far below any gouge cut (a PNG saying 1e-300 made a board of 6e-299 mm);
one coarser than 50 mm holds no relief."""
"""Largest grid made from a board and a pixel size (rows x columns), a 2.5 x 2.5 m board at 0.5 mm:
a mesh or a pattern at a tiny pixel size would otherwise ask for more memory than a machine has
before anything could refuse it."""


@dataclass(frozen=True)
class Heightfield:
    """Removal depth (mm, positive into the wood) on a regular grid over a board.

    Element ``[i, j]`` covers x in [j p, (j + 1) p) and y in [i p, (i + 1) p) of the board
    frame (rows run along y, no flip), with p the pixel size; its value is the depth at the
    pixel's centre. The grid covers the whole board.

    Parameters
    ----------
    depth_mm : ndarray, shape (n_rows, n_columns)
    pixel_mm : float
    board : Board
        Its length must be ``n_columns * pixel_mm`` and its width ``n_rows * pixel_mm``
        (within a thousandth of a pixel).

    Examples
    --------
    >>> import numpy as np
    >>> hf = Heightfield.flat(Board(10, 5, 20), pixel_mm=0.5)
    >>> hf.shape, hf.volume_mm3
    ((10, 20), 0.0)
    """

    depth_mm: np.ndarray
    pixel_mm: float
    board: Board

    def __post_init__(self):
        of_type(self.board, Board, "heightfield board", TargetError, "a targets.board.Board")
        pixel = self.pixel_mm
        _check_pixel(pixel)
        depth = real_array(self.depth_mm, "heightfield depth_mm", TargetError, "a non-empty 2-D array of numbers (mm)")
        if depth.ndim != 2 or depth.size == 0:
            raise TargetError(f"a heightfield needs a non-empty 2-D array of depths; got shape {depth.shape}")
        bad = ~np.isfinite(depth)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise TargetError(f"depth at pixel [{i}, {j}] (x {((j + 0.5) * pixel):g} mm, y {((i + 0.5) * pixel):g} mm) "
                              f"is {depth[i, j]}; every depth must be a finite number of mm")
        negative = depth < 0
        if negative.any():
            i, j = np.argwhere(negative)[0]
            raise TargetError(f"depth at pixel [{i}, {j}] is {depth[i, j]:g} mm; removal depth must be >= 0 mm "
                              "(the board cannot grow)")
        too_deep = depth > self.board.thickness_mm - BOARD_FLOOR_MM
        if too_deep.any():
            i, j = np.unravel_index(np.argmax(depth), depth.shape)
            raise TargetError(f"the target is {depth[i, j]:g} mm deep at pixel [{i}, {j}]; on a "
                              f"{self.board.thickness_mm:g} mm board it may be at most {self.board.thickness_mm - BOARD_FLOOR_MM:g} mm "
                              f"deep (a cut leaves {BOARD_FLOOR_MM:g} mm of board under it)")
        for size, count, name in ((self.board.length_mm, depth.shape[1], "length"), (self.board.width_mm, depth.shape[0], "width")):
            if abs(size - count * pixel) > 1e-3 * pixel:
                raise TargetError(f"board {name} is {size:g} mm but the grid has {count} pixels of {pixel:g} mm = "
                                  f"{count * pixel:g} mm; they must agree")
        depth.flags.writeable = False
        object.__setattr__(self, "depth_mm", depth)
        object.__setattr__(self, "pixel_mm", float(pixel))

    @classmethod
    def flat(cls, board: Board, pixel_mm: float) -> "Heightfield":
        """An uncarved board: zero depth everywhere. The board's size must be whole pixels, at most
        `MAX_CELLS` of them."""
        _check_pixel(pixel_mm)
        rows, columns = board.width_mm / pixel_mm, board.length_mm / pixel_mm
        if rows * columns > MAX_CELLS:
            raise TargetError(f"a {board.length_mm:g} x {board.width_mm:g} mm board at {pixel_mm:g} mm pixels is a "
                              f"grid of {rows * columns:.3g} cells; the limit is {MAX_CELLS}: use a larger pixel size")
        return cls(np.zeros((int(round(rows)), int(round(columns)))), pixel_mm, board)

    @property
    def shape(self) -> tuple:
        return self.depth_mm.shape

    @property
    def x_mm(self) -> np.ndarray:
        """x of each column's pixel centres, shape (n_columns,)."""
        return (np.arange(self.shape[1]) + 0.5) * self.pixel_mm

    @property
    def y_mm(self) -> np.ndarray:
        """y of each row's pixel centres, shape (n_rows,)."""
        return (np.arange(self.shape[0]) + 0.5) * self.pixel_mm

    @property
    def volume_mm3(self) -> float:
        """Removed volume: the sum of depth times pixel area (mm^3)."""
        return float(self.depth_mm.sum() * self.pixel_mm**2)

    @property
    def max_depth_mm(self) -> float:
        return float(self.depth_mm.max())

    def with_depth(self, depth_mm: np.ndarray) -> "Heightfield":
        """The same grid and board with other depths."""
        return Heightfield(depth_mm, self.pixel_mm, self.board)

    def depth_at(self, x_mm, y_mm) -> np.ndarray:
        """Depth of the pixel under each board point (nearest pixel; 0 outside the board)."""
        x, y = (_point_coordinate(value, name) for value, name in ((x_mm, "x_mm"), (y_mm, "y_mm")))
        j = np.floor(x / self.pixel_mm).astype(int)
        i = np.floor(y / self.pixel_mm).astype(int)
        inside = (i >= 0) & (i < self.shape[0]) & (j >= 0) & (j < self.shape[1])
        out = np.zeros(np.broadcast(i, j).shape)
        out[inside] = self.depth_mm[i[inside], j[inside]]
        return out


def _point_coordinate(value, name: str) -> np.ndarray:
    """A point's coordinate as an array; a NaN or infinite one is refused, not taken as off the board."""
    coordinate = real_array(value, f"depth_at {name}", TargetError, "a number or an array of numbers (mm)")
    bad = np.flatnonzero(~np.isfinite(coordinate))
    if bad.size:
        raise TargetError(f"depth_at {name} is {coordinate.flat[bad[0]]} at index {bad[0]}; every point must be "
                          "finite (mm)")
    return coordinate


def _check_pixel(pixel) -> None:
    must = f"a finite number from {MIN_PIXEL_MM:g} to {MAX_PIXEL_MM:g} mm"
    if not MIN_PIXEL_MM <= finite_number(pixel, "pixel size", TargetError, must) <= MAX_PIXEL_MM:
        raise TargetError(f"pixel size is {pixel!r}; it must be {must}")
