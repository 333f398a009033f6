"""Whether a force log can be the cutting force of its take: live.

The reader (:mod:`~nets.recordings.force_log`) checks the file's form; these check what it says,
each against a bound argued here, since a log that fails one would be imported as rows that look
right and are not:

- **Live.** A log whose every sample reads the same force (an unplugged or dead sensor logs a
  flat line, often 0 N) records no cut. Without a clock offset the estimate refuses it as flat;
  with one it would give every frame that force and lose every stall.
"""

import numpy as np

from nets.errors import RecordingError
from nets.recordings.force_log import ForceLog


def check_live(log: ForceLog) -> None:
    """Refuse a log whose every sample reads one force (a dead or unplugged sensor).

    Examples
    --------
    >>> check_live(ForceLog(np.arange(3) * 0.001, np.zeros(3), "force.csv"))
    Traceback (most recent call last):
    ...
    nets.errors.RecordingError: the force in force log force.csv is 0 N at every one of its 3 samples (flat); ...
    """
    if np.ptp(log.force_n) == 0:
        raise RecordingError(f"the force in force log {log.source} is {float(log.force_n[0]):.6g} N at every one of "
                             f"its {log.force_n.size} samples (flat); a log of cuts changes as the edge goes in and out "
                             "of the wood: check that the sensor is plugged in and logging")
