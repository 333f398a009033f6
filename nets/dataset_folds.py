"""Splits of a cut dataset by cut, for cross-validation: every cut lies in one fold only."""

from __future__ import annotations

import numbers
from typing import TYPE_CHECKING

import numpy as np

from nets.errors import DatasetError
from robot_model.values import of_type, seed_number

if TYPE_CHECKING:
    from nets.dataset import CutDataset


def grouped_kfold(dataset: CutDataset, n_folds: int = 5,
                  seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """K-fold (train_rows, test_rows) index pairs in which every cut lies in one fold only.

    Frames of one cut are strongly correlated, so a split that put some of them in training
    and others in the test fold would overstate how well a model predicts a new cut.

    Parameters
    ----------
    dataset : CutDataset
    n_folds : int
        At least 2 and at most ``dataset.n_cuts``.
    seed : int
        Seeds the shuffle of cuts among folds, a whole number in [0, 2**32 - 1] (the seeds numpy takes).

    Returns
    -------
    list of (ndarray, ndarray)
        ``n_folds`` pairs of int64 row indices; each row is in exactly one test fold.

    Raises
    ------
    DatasetError
        For a ``dataset`` that is not a CutDataset, ``n_folds`` as :func:`check_folds`, or another seed.
    """
    check_folds(dataset, n_folds)
    seed = seed_number(seed, "seed", DatasetError)
    from sklearn.model_selection import GroupKFold  # imported here: it takes a second to load

    splitter = GroupKFold(n_splits=int(n_folds), shuffle=True, random_state=seed)
    return list(splitter.split(np.zeros((len(dataset), 1)), groups=dataset.cut_index))


def check_folds(dataset: CutDataset, n_folds: int) -> None:
    """Refuse a ``dataset`` that is not a :class:`nets.dataset.CutDataset` (whose rows know their cuts), and
    ``n_folds`` unless it is an integer from 2 to ``dataset.n_cuts``: a caller that makes folders or trains
    before splitting checks this first.

    Raises
    ------
    DatasetError
    """
    from nets.dataset import CutDataset   # nets.dataset imports this module

    of_type(dataset, CutDataset, "dataset", DatasetError, "a nets.dataset.CutDataset: "
            "nets.dataset.load_dataset(path) reads one")
    if isinstance(n_folds, bool) or not isinstance(n_folds, numbers.Integral) or n_folds < 2:
        raise DatasetError(f"n_folds is {n_folds!r}; it must be an integer >= 2, for a "
                           "training and a test fold")
    if n_folds > dataset.n_cuts:
        raise DatasetError(f"n_folds is {n_folds} but {dataset.source} has only {dataset.n_cuts} "
                           "cuts; every test fold needs at least one whole cut")
