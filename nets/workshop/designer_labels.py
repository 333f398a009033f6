"""Simulated designer labels: the workshop's stand-in for a designer marking frames by eye.

The paper (section 3.2) lets the designer add labels of their own to the training data, such
as a rough surface or a crisp edge, which are then learned like the built-in event labels.
No designer has marked real boards for this project, so the workshop provides one such label
from its own physics, for tests and demos. It is simulated: it says what the workshop's
tear-out model does, not what a person would call rough on real timber.

- ``rough_surface``: the frame carved wood, and tear-out (fibres split below the edge's
  path, cutting against the grain; docs/workshop.md section 3) went deeper than
  ``torn_depth_mm`` below it. 0.3 mm is about what a light sanding takes off, so a
  shallower tear leaves a floor that cleans up, a deeper one a visibly torn groove. The
  threshold is this project's calibration, not a measurement.

Sessions add the labels they are asked for as extra 0/1 columns of the dataset
(``record_session(..., designer_labels=("rough_surface",))``, ``carve workshop
--designer-labels rough_surface``); by default they add none.
"""

from dataclasses import dataclass

import numpy as np

from nets.errors import NetsError
from nets.workshop.physics import FrameOutcomes


@dataclass(frozen=True)
class RoughSurface:
    """A frame whose groove floor is torn: carved, with tear-out deeper than ``torn_depth_mm``.

    Examples
    --------
    >>> from nets.workshop import FrameCommands, Workshop
    >>> cuts = {grain: FrameCommands.constant_cuts(n_cuts=20, frames_per_cut=10, tool_angle_deg=25.0,
    ...                                           grain_angle_deg=grain, feed_mm_s=20.0,
    ...                                           target_depth_mm=2.0, target_length_mm=80.0)
    ...         for grain in (0.0, 180.0)}
    >>> rough = {grain: RoughSurface().label(Workshop(seed=0).carve(c)).mean() for grain, c in cuts.items()}
    >>> float(rough[0.0]), bool(rough[180.0] > 0.5)
    (0.0, True)
    """

    torn_depth_mm: float = 0.3
    name: str = "rough_surface"

    def label(self, outcomes: FrameOutcomes) -> np.ndarray:
        """1 where the frame is rough, else 0: int8 of shape (n_frames,)."""
        rough = outcomes.material_removal & (outcomes.tearout_depth_mm > self.torn_depth_mm)
        return rough.astype(np.int8)


SIMULATED_DESIGNER_LABELS = {label.name: label for label in (RoughSurface(),)}
"""The designer labels the workshop can simulate, by name."""


def simulated_designer_label(name: str):
    """The simulated label called ``name``, refusing an unknown one with the known names."""
    try:
        return SIMULATED_DESIGNER_LABELS[name]
    except KeyError:
        known = ", ".join(sorted(SIMULATED_DESIGNER_LABELS))
        raise NetsError(f"designer label {name!r} is not one the workshop simulates; it knows: {known}") from None
