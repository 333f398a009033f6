"""The removal heightfield of a scanned board: how deep the wood was cut at each pixel.

It is laid out like a target (contract 3 of DESIGN.md): element ``[i, j]`` covers x in
``[j p, (j + 1) p)`` and y in ``[i p, (i + 1) p)`` of the board frame, its value taken at the
pixel's centre. Depth is positive into the wood; NaN marks a pixel the scan did not see.
"""

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from nets.errors import ScanError


@dataclass(frozen=True, eq=False)
class RemovalField:
    """Removal depth over the board's top, on a grid of square pixels.

    Parameters
    ----------
    depth_mm : ndarray, shape (ny, nx)
        Removal at each pixel centre (mm, positive into the wood, NaN where nothing was seen).
        A scan reads small negative values where its noise lifts the surface; they are kept.
    pixel_mm : float
        Pixel size (mm).
    registration : ScanRegistration, optional
        How a loaded scan was put into the board frame; None for a field built directly.

    Examples
    --------
    >>> import numpy as np
    >>> field = RemovalField(np.zeros((4, 6)), 0.5)
    >>> field.length_mm, field.width_mm
    (3.0, 2.0)
    >>> float(field.sample(np.array([1.0]), np.array([0.75]))[0])
    0.0
    """

    depth_mm: np.ndarray
    pixel_mm: float
    registration: object = None

    def __post_init__(self):
        depth = np.array(self.depth_mm, dtype=float)
        if depth.ndim != 2 or depth.size == 0:
            raise ScanError(f"a removal field needs a non-empty 2-D array of depths; got shape {depth.shape}")
        if np.isinf(depth).any():
            i, j = np.argwhere(np.isinf(depth))[0]
            raise ScanError(f"removal depth_mm at pixel [{i}, {j}] is {depth[i, j]}; it must be finite "
                            "(or NaN where the scan saw nothing)")
        pixel = float(self.pixel_mm)
        if not np.isfinite(pixel) or pixel <= 0:
            raise ScanError(f"removal field pixel_mm is {self.pixel_mm}; it must be > 0 mm")
        depth.flags.writeable = False
        object.__setattr__(self, "depth_mm", depth)
        object.__setattr__(self, "pixel_mm", pixel)

    @property
    def length_mm(self) -> float:
        """Extent along the board's x axis (mm)."""
        return self.depth_mm.shape[1] * self.pixel_mm

    @property
    def width_mm(self) -> float:
        """Extent along the board's y axis (mm)."""
        return self.depth_mm.shape[0] * self.pixel_mm

    @property
    def x_mm(self) -> np.ndarray:
        """Pixel-centre x of each column, shape (nx,) (mm)."""
        return (np.arange(self.depth_mm.shape[1]) + 0.5) * self.pixel_mm

    @property
    def y_mm(self) -> np.ndarray:
        """Pixel-centre y of each row, shape (ny,) (mm)."""
        return (np.arange(self.depth_mm.shape[0]) + 0.5) * self.pixel_mm

    def sample(self, x_mm, y_mm) -> np.ndarray:
        """Removal at board points, bilinear between pixel centres (mm), the shape of ``x_mm``.

        The edge pixels hold out to the board's edges; NaN off the board and next to a pixel
        the scan did not see.
        """
        x = np.asarray(x_mm, dtype=float)
        y = np.asarray(y_mm, dtype=float)
        ny, nx = self.depth_mm.shape
        rows = np.clip(y / self.pixel_mm - 0.5, 0.0, ny - 1.0)
        columns = np.clip(x / self.pixel_mm - 0.5, 0.0, nx - 1.0)
        i0 = np.minimum(np.floor(rows).astype(int), max(ny - 2, 0))
        j0 = np.minimum(np.floor(columns).astype(int), max(nx - 2, 0))
        i1, j1 = np.minimum(i0 + 1, ny - 1), np.minimum(j0 + 1, nx - 1)
        fi, fj = rows - i0, columns - j0
        total = np.zeros(np.broadcast(x, y).shape)
        for i, j, weight in ((i0, j0, (1 - fi) * (1 - fj)), (i0, j1, (1 - fi) * fj),
                             (i1, j0, fi * (1 - fj)), (i1, j1, fi * fj)):
            # A neighbour that carries no weight must not spread its NaN (an unseen pixel).
            total += np.where(weight > 0, self.depth_mm[i, j] * weight, 0.0)
        inside = (x >= 0) & (x <= self.length_mm) & (y >= 0) & (y <= self.width_mm)
        return np.where(inside, total, np.nan)

    def coverage(self, x_mm=None, y_mm=None, radius_mm: float = 0.0) -> tuple[float, float]:
        """How much of the board the scan saw, and how much it missed in holes.

        A hole is an unseen region enclosed by seen pixels (it touches no edge of the board):
        the scan reached there but has no surface. Unseen pixels joined to an edge lie outside
        the scan's outline, where a scan that misses the board, or is misplaced on it, leaves
        them.

        Parameters
        ----------
        x_mm, y_mm : array_like, shape (n,), optional
            Board points (mm), e.g. a cut's frames: only pixels with their centre within
            ``radius_mm`` of one count. None: the whole board.
        radius_mm : float

        Returns
        -------
        seen, in_holes : float
            Shares (0 to 1) of the pixels counted; NaN where no pixel centre is near a point.

        Examples
        --------
        >>> depth = np.zeros((5, 8)); depth[2, 2] = np.nan; depth[:, 6:] = np.nan
        >>> field = RemovalField(depth, 1.0)
        >>> field.coverage()
        (0.725, 0.025)
        >>> field.coverage([2.5], [2.5], radius_mm=0.1)
        (0.0, 1.0)
        """
        seen = np.isfinite(self.depth_mm)
        holes = ndimage.binary_fill_holes(seen) & ~seen
        if x_mm is None:
            return float(seen.mean()), float(holes.mean())
        points = np.column_stack([np.ravel(x_mm), np.ravel(y_mm)])
        x, y = np.meshgrid(self.x_mm, self.y_mm)
        distance, _ = cKDTree(points).query(np.column_stack([x.ravel(), y.ravel()]), distance_upper_bound=radius_mm)
        near = np.isfinite(distance)
        if not near.any():
            return float("nan"), float("nan")
        return float(seen.ravel()[near].mean()), float(holes.ravel()[near].mean())
