"""The tool-damaging label of a recorded cut: a stall, seen in the force and the tip's speed.

A gouge that stalls is pushed hard and goes nowhere: the edge has caught, and pushing on
risks chipping it or springing the holder. So a cut has stalled where the force is above
``force_n`` while the tip moves slower than ``speed_mm_s``. As in the dataset's contract
(``tool_damaging``: the cut stalled at or before this frame), the frame where it happened
and every later one are labelled. The default force, 200 N, is 80 % of the default gouge's
force limit (``robot_model.gouge.Gouge.force_limit_n``, an assumption of this project
explained on docs/workshop.md): a carver's push on a caught edge approaches, but by the
time it is recorded has not yet reached, what breaks it.
"""

from dataclasses import dataclass

import numpy as np

from nets.errors import RecordingError
from nets.recordings.force_log import ForceLog
from nets.recordings.tip_track import TipTrack
from robot_model.gouge import DEFAULT_GOUGE

_LIMIT_FRACTION = 0.8


@dataclass(frozen=True)
class StallRule:
    """When a recorded cut counts as stalled.

    Parameters
    ----------
    force_n : float
        Force above which a slow tip is stalled (N).
    speed_mm_s : float
        Speed below which a pushed tip is stalled (mm/s).

    Examples
    --------
    >>> t = np.arange(0.0, 2.0, 0.01)
    >>> tip = TipTrack(t, np.zeros((t.size, 3)), np.tile([0.0, 0.0, 1.0], (t.size, 1)), np.where(t < 1.5, 20.0, 0.5))
    >>> log = ForceLog(t, np.where(t < 1.2, 80.0, 230.0))
    >>> round(StallRule().first_stall_s(tip, log, 0.0, 2.0), 2)
    1.5
    """

    force_n: float = _LIMIT_FRACTION * DEFAULT_GOUGE.force_limit_n
    speed_mm_s: float = 2.0

    def __post_init__(self):
        for name, unit in (("force_n", "N"), ("speed_mm_s", "mm/s")):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise RecordingError(f"stall {name} is {value!r}; it must be > 0 {unit}")

    def first_stall_s(self, tip: TipTrack, force: ForceLog, start_s: float, end_s: float) -> float | None:
        """The first moment in ``[start_s, end_s]`` (motion-capture clock) the cut was stalled.

        Parameters
        ----------
        tip : TipTrack
        force : ForceLog
            On the motion-capture clock.
        start_s, end_s : float
            The cut's span (s).

        Returns
        -------
        float or None
            None where it never stalled.
        """
        inside = (force.time_s >= start_s) & (force.time_s <= end_s)
        when = force.time_s[inside]
        speed = np.interp(when, tip.time_s, tip.speed_mm_s)
        stalled = (force.force_n[inside] > self.force_n) & (speed < self.speed_mm_s)
        return float(when[np.argmax(stalled)]) if stalled.any() else None
