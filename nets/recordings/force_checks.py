"""Whether a force log can be the cutting force of its take: live, sampled fast enough.

The reader (:mod:`~nets.recordings.force_log`) checks the file's form; these check what it says,
each against a bound argued here, since a log that fails one would be imported as rows that look
right and are not:

- **Live.** A log whose every sample reads the same force (an unplugged or dead sensor logs a
  flat line, often 0 N) records no cut. Without a clock offset the estimate refuses it as flat;
  with one it would give every frame that force and lose every stall.
- **Sampled fast enough.** A frame's force is the mean of the log over ``force_window_s``
  (25 ms); with fewer than ``MIN_WINDOW_SAMPLES`` (2) samples in the window that mean is one
  sample, or an interpolation between two outside it, and the peaks (the stall label's force)
  fall between samples. So the log's rate must be at least ``2 / force_window_s``: 80 Hz.
"""

import numpy as np

from nets.errors import RecordingError
from nets.recordings.force_log import ForceLog

MIN_WINDOW_SAMPLES = 2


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


def check_sample_rate(log: ForceLog, window_s: float) -> None:
    """Refuse a log too sparse for ``window_s``, the window each frame's force is averaged over (s).

    Examples
    --------
    >>> check_sample_rate(ForceLog(np.arange(5) * 0.1, np.arange(5.0), "force.csv"), 0.025)
    Traceback (most recent call last):
    ...
    nets.errors.RecordingError: force log force.csv is sampled at 10 Hz (0.1 s apart, median); ... at least 80 Hz
    """
    least_hz = MIN_WINDOW_SAMPLES / window_s
    rate_hz = log.sample_rate_hz
    if rate_hz < least_hz * (1.0 - 1e-9):
        raise RecordingError(f"force log {log.source} is sampled at {rate_hz:.4g} Hz ({1.0 / rate_hz:.4g} s apart, "
                             f"median); each frame's force is the mean over {window_s * 1000:g} ms, which must hold "
                             f"{MIN_WINDOW_SAMPLES} samples or more: log at least {least_hz:g} Hz")
