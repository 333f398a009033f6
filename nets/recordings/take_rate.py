"""A take's sample rate checked against what tracking a carving stroke needs.

The tip's position and shaft are smoothed by a quadratic Savitzky-Golay filter over 0.2 s
(:class:`~nets.recordings.tip_track.Smoothing`), which needs five samples at least: below
``MIN_FRAME_RATE_HZ`` (25 Hz) the window stretches past 0.2 s and smooths a stroke's bends and
its entry and exit away, and a frame 2 mm along a stroke at 20 mm/s falls between samples. Motive
holds its take to the Export Frame Rate it states; the plain layout states none, so a take whose
``time_s`` holds milliseconds reads as a thousand times too slow (0.1 Hz for 100 Hz), and was
blamed on tracking gaps and short cuts. A rate under the least is refused, and where a thousand
times it would be a capture system's (25 Hz to ``MAX_FRAME_RATE_HZ``), the refusal says the time
looks like milliseconds.
"""

from nets.errors import RecordingError
from nets.recordings.tracks import MocapRecording

MIN_FRAME_RATE_HZ = 25.0
MAX_FRAME_RATE_HZ = 10_000.0
"""Faster than any optical capture system records a rigid body (OptiTrack's fastest cameras: about 1 kHz
at full frame, a few kHz windowed)."""


def check_take_rate(recording: MocapRecording) -> None:
    """Refuse a take sampled under `MIN_FRAME_RATE_HZ`, naming milliseconds where they would explain it.

    Examples
    --------
    >>> import numpy as np
    >>> check_take_rate(MocapRecording(np.arange(3) * 10.0, 0.1, {}, "take.csv"))
    Traceback (most recent call last):
    ...
    nets.errors.RecordingError: take.csv is sampled at 0.1 Hz (10 s apart); tracking a stroke needs at least 25 Hz ...
    """
    rate_hz = recording.frame_rate_hz
    if rate_hz >= MIN_FRAME_RATE_HZ:
        return
    message = (f"{recording.source} is sampled at {rate_hz:.4g} Hz ({1.0 / rate_hz:.4g} s apart); tracking a stroke "
               f"needs at least {MIN_FRAME_RATE_HZ:g} Hz (five samples in the tip's 0.2 s smoothing window)")
    if MIN_FRAME_RATE_HZ <= 1000.0 * rate_hz <= MAX_FRAME_RATE_HZ:
        span_s = float(recording.time_s[-1] - recording.time_s[0])
        message += (f"; read as milliseconds it is {1000.0 * rate_hz:.4g} Hz over {span_s / 1000.0:.4g} s, so its "
                    "time looks like milliseconds: write it in seconds")
    raise RecordingError(message)
