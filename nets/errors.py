"""Exceptions of the learned-material side, under the project's ``CarvingError``."""

from robot_model.errors import CarvingError


class NetsError(CarvingError):
    """Bad input to the learned-material side: datasets, models, the workshop."""


class DatasetError(NetsError):
    """A cut dataset that breaks contract 1 (the cut dataset of ``DESIGN.md``)."""


class ScanError(NetsError):
    """A scan of a carved board that cannot be read, registered to the board or measured."""


class RecordingError(NetsError):
    """A motion-capture recording, force log or pivot recording that cannot be read or used."""
