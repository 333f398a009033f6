"""Domain boundaries: where a dataset says cuts were made, how to explore inside it, and where
nets trained on it may be trusted.

The paper narrows the robot's exploration to the range a skilled carver worked in, and
notes that the range of tool angle and depth changes with the grain direction (the carver
eases off across and against the grain). :class:`ExplorationDomain` captures exactly that: for
each explored parameter, a low and a high bound that vary with the grain angle, taken from
the per-cut values of a dataset; :func:`latin_hypercube_cuts` draws a stratified sample
inside it, the "finely interpolated" cuts of the paper's second stage.
"""

from dataclasses import dataclass

import numpy as np

from nets.dataset import CutDataset
from nets.errors import NetsError

CUT_PARAMETERS = ("start_angle_deg", "end_angle_deg", "target_depth_mm", "feed_mm_s", "target_length_mm")
"""Per-cut parameters an exploration varies, besides the grain angle."""

_GRAIN_CLASSES_DEG = (0.0, 60.0, 120.0, 180.0)  # with, across, against the grain
_MIN_CUTS_PER_CLASS = 5


def per_cut_parameters(dataset: CutDataset) -> dict:
    """Per-cut summary of a dataset, arrays of shape (n_cuts,) in ``dataset.cut_ids`` order.

    ``start_angle_deg`` and ``end_angle_deg`` are the tool angle at the first and last frame,
    ``grain_angle_deg``, ``feed_mm_s`` and ``target_depth_mm`` the cut's mean.
    """
    index = dataset.cut_index
    counts = np.bincount(index)
    order = np.lexsort((dataset["frame"], index))
    first = order[np.r_[0, np.cumsum(counts)[:-1]]]
    last = order[np.cumsum(counts) - 1]
    mean = lambda column: np.bincount(index, weights=dataset[column]) / counts
    return {
        "grain_angle_deg": mean("grain_angle_deg"),
        "start_angle_deg": dataset["tool_angle_deg"][first],
        "end_angle_deg": dataset["tool_angle_deg"][last],
        "target_depth_mm": mean("target_depth_mm"),
        "feed_mm_s": mean("feed_mm_s"),
        "target_length_mm": dataset["target_length_mm"][first],
    }


@dataclass(frozen=True)
class ExplorationDomain:
    """Bounds of each cut parameter, as piecewise-linear functions of the grain angle.

    Attributes
    ----------
    grain_range_deg : (float, float)
        The grain angles the dataset covers.
    grain_centres_deg : ndarray, shape (n_classes,)
        Centres of the grain classes (with, across, against) the bounds are given at.
    low, high : dict of str to ndarray, shape (n_classes,)
        For each name in :data:`CUT_PARAMETERS`, the bound at each grain-class centre.
    """

    grain_range_deg: tuple
    grain_centres_deg: np.ndarray
    low: dict
    high: dict

    @classmethod
    def from_dataset(cls, dataset: CutDataset, quantiles=(0.05, 0.95)) -> "ExplorationDomain":
        """The bounds a dataset's cuts span: per grain class, the given quantiles of each parameter.

        Only the dataset's successful cuts count (they remove material and damage nothing):
        the domain is where cutting works, not where it was tried. A grain class with fewer
        than five successful cuts borrows the bounds of all of them.
        """
        params = per_cut_parameters(dataset)
        cut_success = np.zeros(dataset.n_cuts, dtype=bool)
        cut_damaged = np.zeros(dataset.n_cuts, dtype=bool)
        np.logical_or.at(cut_success, dataset.cut_index, dataset["material_removal"] == 1)
        np.logical_or.at(cut_damaged, dataset.cut_index, dataset["tool_damaging"] == 1)
        good = cut_success & ~cut_damaged
        if good.sum() < _MIN_CUTS_PER_CLASS:
            raise NetsError(f"the dataset has {int(good.sum())} successful cuts; a domain needs at "
                            f"least {_MIN_CUTS_PER_CLASS}")
        grain = params["grain_angle_deg"][good]
        edges = np.asarray(_GRAIN_CLASSES_DEG)
        centres = 0.5 * (edges[1:] + edges[:-1])
        low = {name: np.empty(centres.size) for name in CUT_PARAMETERS}
        high = {name: np.empty(centres.size) for name in CUT_PARAMETERS}
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
            in_class = (grain >= a) & (grain <= b)
            pick = in_class if in_class.sum() >= _MIN_CUTS_PER_CLASS else np.ones_like(in_class)
            for name in CUT_PARAMETERS:
                low[name][k], high[name][k] = np.quantile(params[name][good][pick], quantiles)
        return cls((float(grain.min()), float(grain.max())), centres, low, high)

    def bounds(self, name: str, grain_angle_deg) -> tuple:
        """Low and high bound of parameter ``name`` at the given grain angles."""
        g = np.asarray(grain_angle_deg, float)
        return (np.interp(g, self.grain_centres_deg, self.low[name]),
                np.interp(g, self.grain_centres_deg, self.high[name]))


def latin_hypercube_cuts(domain: ExplorationDomain, n_cuts: int, seed: int) -> dict:
    """``n_cuts`` cut parameters spread through the domain by Latin hypercube sampling.

    The grain angle is stratified over the domain's grain range; every other parameter is
    stratified between its bounds at that grain angle. Returns a dict of arrays of shape
    (n_cuts,) keyed by ``grain_angle_deg`` and :data:`CUT_PARAMETERS`.
    """
    if n_cuts < 1:
        raise NetsError(f"n_cuts is {n_cuts}; an exploration needs at least 1 cut")
    from scipy.stats import qmc   # here: scipy.stats takes seconds to import, and loading a bundle needs none of it

    unit = qmc.LatinHypercube(d=1 + len(CUT_PARAMETERS), seed=np.random.default_rng(seed)).random(n_cuts)
    g_low, g_high = domain.grain_range_deg
    grain = g_low + unit[:, 0] * (g_high - g_low)
    cuts = {"grain_angle_deg": grain}
    for k, name in enumerate(CUT_PARAMETERS, start=1):
        low, high = domain.bounds(name, grain)
        cuts[name] = low + unit[:, k] * (high - low)
    return cuts


@dataclass(frozen=True)
class DomainOfValidity:
    """Where a net's inputs may be trusted: a box, and a density of the training inputs.

    The box is each input's range in the training data. The density is a Gaussian kernel
    estimate over a seeded subsample of the training inputs, in standardised input space; a
    point whose log density falls below the ``quantile`` of the training points' own log
    densities lies in a hole of the data, however well it sits inside the box. Both are
    smooth in the inputs (the box as linear bounds), so a planner can use them as constraints.

    Attributes
    ----------
    columns : tuple of str
        The inputs, in order.
    low, high : ndarray, shape (n_inputs,)
        The box, in the inputs' units.
    mean, scale : ndarray, shape (n_inputs,)
        Standardisation of the inputs.
    centres : ndarray, shape (n_centres, n_inputs)
        Kernel centres, standardised.
    bandwidth : float
        Kernel width in standardised units (Scott's rule for the number of centres).
    log_density_threshold : float
        Log density below which a point is outside the domain.
    """

    columns: tuple
    low: np.ndarray
    high: np.ndarray
    mean: np.ndarray
    scale: np.ndarray
    centres: np.ndarray
    bandwidth: float
    log_density_threshold: float

    @classmethod
    def from_inputs(cls, X: np.ndarray, columns, n_centres: int = 200, quantile: float = 0.01,
                    seed: int = 0) -> "DomainOfValidity":
        """The domain of inputs ``X``, shape (n, n_inputs)."""
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[0] < 2 or X.shape[1] != len(columns):
            raise NetsError(f"a domain needs at least 2 rows of {len(columns)} inputs; got shape {X.shape}")
        mean, scale = X.mean(axis=0), X.std(axis=0)
        scale = np.where(scale > 1e-12, scale, 1.0)
        rng = np.random.default_rng(seed)
        pick = rng.choice(X.shape[0], size=min(n_centres, X.shape[0]), replace=False)
        centres = (X[pick] - mean) / scale
        bandwidth = float(centres.shape[0] ** (-1.0 / (X.shape[1] + 4)))
        domain = cls(tuple(columns), X.min(axis=0), X.max(axis=0), mean, scale, centres, bandwidth, -np.inf)
        threshold = float(np.quantile(domain.log_density(X), quantile))
        return cls(tuple(columns), domain.low, domain.high, mean, scale, centres, bandwidth, threshold)

    def log_density(self, X: np.ndarray) -> np.ndarray:
        """Log of the kernel density (up to a constant) at inputs of shape (n, n_inputs)."""
        z = (np.asarray(X, dtype=float) - self.mean) / self.scale
        squared = ((z[:, None, :] - self.centres[None, :, :]) ** 2).sum(axis=-1)
        exponent = -0.5 * squared / self.bandwidth**2
        peak = exponent.max(axis=1, keepdims=True)
        return (peak + np.log(np.exp(exponent - peak).mean(axis=1, keepdims=True)))[:, 0]

    def contains(self, X: np.ndarray) -> np.ndarray:
        """Which inputs, shape (n, n_inputs), lie inside the box and above the density threshold."""
        X = np.asarray(X, dtype=float)
        in_box = np.all((X >= self.low) & (X <= self.high), axis=1)
        return in_box & (self.log_density(X) >= self.log_density_threshold)

    def to_dict(self) -> dict:
        """A JSON-ready description (for a model bundle's manifest)."""
        return {"columns": list(self.columns), "low": self.low.tolist(), "high": self.high.tolist(),
                "mean": self.mean.tolist(), "scale": self.scale.tolist(), "centres": self.centres.tolist(),
                "bandwidth": self.bandwidth, "log_density_threshold": self.log_density_threshold}

    @classmethod
    def from_dict(cls, data: dict) -> "DomainOfValidity":
        try:
            columns = tuple(data["columns"])
            arrays = {key: np.asarray(data[key], dtype=float) for key in ("low", "high", "mean", "scale", "centres")}
            bandwidth, threshold = float(data["bandwidth"]), float(data["log_density_threshold"])
        # OverflowError: an integer too big for a float
        except (KeyError, TypeError, ValueError, OverflowError) as error:
            raise NetsError(f"the domain description is incomplete or malformed: {error}") from None
        if not all(isinstance(column, str) for column in columns):
            raise NetsError(f"domain columns are {columns!r}; each must be the name of an input")
        n = len(columns)
        for key in ("low", "high", "mean", "scale"):
            if arrays[key].shape != (n,):
                raise NetsError(f"domain {key} has shape {arrays[key].shape}; expected ({n},)")
        if arrays["centres"].ndim != 2 or arrays["centres"].shape[1] != n:
            raise NetsError(f"domain centres have shape {arrays['centres'].shape}; expected (m, {n})")
        for key, values in arrays.items():
            if not np.isfinite(values).all():
                raise NetsError(f"domain {key} holds a NaN or infinite value; every number must be finite")
        if (crossed := np.flatnonzero(arrays["low"] > arrays["high"])).size:   # an empty box: no input inside it
            k = int(crossed[0])
            raise NetsError(f"domain column {columns[k]!r} has low {float(arrays['low'][k])!r} above its high "
                            f"{float(arrays['high'][k])!r}; low must be <= high, or the domain holds no input")
        if not (arrays["scale"] > 0).all() or not (np.isfinite(bandwidth) and bandwidth > 0):
            raise NetsError(f"domain scale and bandwidth must be > 0; they are {arrays['scale'].tolist()} and "
                            f"{bandwidth!r}")
        if not np.isfinite(threshold):
            raise NetsError(f"domain log_density_threshold is {threshold!r}; it must be finite")
        return cls(columns, arrays["low"], arrays["high"], arrays["mean"], arrays["scale"], arrays["centres"],
                   bandwidth, threshold)
