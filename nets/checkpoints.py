"""Training's checkpoints: each cross-validation fold and each fitted net, kept as it finishes.

``carve train`` keeps them in a staging folder beside its ``--out`` (``.NAME.training``), so a
run that is interrupted (Ctrl-C, a kill, a crash) loses at most the fit it was in: the same
command run again reads back what was kept, fits only the rest, and writes the bundle an
uninterrupted run writes. An entry is keyed by the SHA-256 of the training data's content, the
net's recipe, the folds, the seed and the library versions, so nothing is reused for other data
or settings. Entries are ``.npz`` files (never pickle) written whole or not at all; one that
cannot be read is fitted again. The folder goes once the bundle is written. A training refused
for its data or settings (a rerun is refused the same way) discards the entries it wrote or read,
which no run could use, and the folder if that leaves it empty; an interrupt keeps them.
"""

import hashlib
import json
import shutil
import zipfile
from pathlib import Path

import numpy as np

from nets.bundle import TrainedNet
from robot_model.files import atomic_output

#: Raised into the key, so that entries of an older layout are never read as this one.
CHECKPOINT_FORMAT = 1
_NET_TEXT = ("name", "kind", "activation", "rows")
_NET_TUPLES = ("inputs", "input_units", "outputs", "output_units")


def staging_folder(out) -> Path:
    """Where ``carve train --out OUT`` keeps its checkpoints: ``.OUT.training`` beside ``OUT``."""
    out = Path(out)
    return out.parent / f".{out.name}.training"


class TrainingCheckpoints:
    """A folder of training checkpoints.

    Parameters
    ----------
    folder : str or Path
        Made by :meth:`open` if missing.
    after_save : callable, optional
        Called with an entry's name once it is kept (a progress hook; the tests interrupt a
        training through it).

    Attributes
    ----------
    reused, saved : list of str
        The entries read back, and those fitted and kept, by this object.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> kept = TrainingCheckpoints(pathlib.Path(tempfile.mkdtemp()) / ".bundle.training").open()
    >>> sorted(p.name for p in kept.folder.parent.iterdir()), kept.reused
    (['.bundle.training'], [])
    """

    def __init__(self, folder, after_save=None):
        self.folder, self.after_save = Path(folder), after_save
        self.reused, self.saved = [], []

    def open(self) -> "TrainingCheckpoints":
        """Make the folder (an unwritable place fails here, before any training)."""
        self.folder.mkdir(exist_ok=True)
        return self

    def for_net(self, recipe, dataset, n_folds: int, seed: int) -> "NetCheckpoints":
        """The entries of one net of a training: its folds and its fitted ensemble."""
        from nets.training import dataset_sha256, library_versions

        fingerprint = {"format": CHECKPOINT_FORMAT, "recipe": repr(recipe), "data_sha256": dataset_sha256(dataset),
                       "folds": n_folds, "seed": seed, "libraries": library_versions()}
        digest = hashlib.sha256(json.dumps(fingerprint, sort_keys=True).encode()).hexdigest()
        return NetCheckpoints(self, f"{recipe.name}-{digest[:24]}")

    def remove(self):
        shutil.rmtree(self.folder, ignore_errors=True)

    def discard(self):
        """Remove the entries this object wrote or read back, and the folder if nothing else is in it.

        For a training refused for its data or settings: its entries are keyed by them, so no run
        would use them; entries of other data or settings (another run's, interrupted) stay.
        """
        for name in dict.fromkeys(self.saved + self.reused):
            (self.folder / f"{name}.npz").unlink(missing_ok=True)
        try:
            self.folder.rmdir()
        except OSError:   # other entries are in it, or it is gone
            pass

    def kept(self) -> int:
        """Entries in the folder now: what a rerun reads back. Counted on disk, not from ``saved``: an
        interrupt can land after an entry's file is in place and before it is noted as saved."""
        return len(list(self.folder.glob("*.npz")))

    def read(self, name: str):
        """The arrays of entry ``name``, or None if it is missing or cannot be read."""
        try:
            with np.load(self.folder / f"{name}.npz", allow_pickle=False) as stored:
                arrays = {key: stored[key] for key in stored.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile):
            return None
        return arrays

    def write(self, name: str, arrays: dict):
        with atomic_output(self.folder / f"{name}.npz", "wb") as file:
            np.savez(file, **arrays)
        self.saved.append(name)
        if self.after_save is not None:
            self.after_save(name)


class NetCheckpoints:
    """The kept folds and ensemble of one net, under one key (see :meth:`TrainingCheckpoints.for_net`)."""

    def __init__(self, keeper: TrainingCheckpoints, key: str):
        self.keeper, self.key = keeper, key

    def load_fold(self, fold: int, test: np.ndarray):
        """``{"predicted", "score"}`` (and ``"transferred"``) of a kept fold, or None.

        A fold kept for other test rows is not used (it cannot be, under the same key).
        """
        name = f"{self.key}-fold{fold}"
        arrays = self.keeper.read(name)
        if arrays is None or not {"predicted", "score"} <= set(arrays) or not np.array_equal(arrays.get("test"), test):
            return None
        self.keeper.reused.append(name)
        return arrays

    def save_fold(self, fold: int, test: np.ndarray, predicted: np.ndarray, score: np.ndarray, transferred=None):
        arrays = {"test": test, "predicted": predicted, "score": score}
        if transferred is not None:
            arrays["transferred"] = transferred
        self.keeper.write(f"{self.key}-fold{fold}", arrays)

    def load_net(self) -> TrainedNet | None:
        """The kept ensemble, exactly as it was fitted, or None."""
        name = f"{self.key}-net"
        arrays = self.keeper.read(name)
        try:
            members = tuple({key.split("_", 1)[1]: value for key, value in arrays.items() if key.startswith(f"m{k}_")}
                            for k in range(int(arrays["members"])))
            net = TrainedNet(**{field: str(arrays[field]) for field in _NET_TEXT},
                             **{field: tuple(str(v) for v in arrays[field]) for field in _NET_TUPLES},
                             layer_sizes=tuple(int(n) for n in arrays["layer_sizes"]), members=members)
        except (TypeError, KeyError, AttributeError):   # missing, or not an entry of this layout
            return None
        self.keeper.reused.append(name)
        return net

    def save_net(self, net: TrainedNet):
        arrays = {field: np.array(getattr(net, field)) for field in _NET_TEXT + _NET_TUPLES}
        arrays |= {"layer_sizes": np.array(net.layer_sizes), "members": np.array(len(net.members))}
        arrays |= {f"m{k}_{key}": value for k, member in enumerate(net.members) for key, value in member.items()}
        self.keeper.write(f"{self.key}-net", arrays)
