"""Numeric options checked where they are parsed, so that a bad value never reaches the work (and the
names of designer labels, `label`, printable before any message repeats them).

Each option's type is a :func:`number` with its range: argparse then refuses a value outside it
in one line that names the option, the value and the range, e.g.
``carve plan: error: argument --workers: -3 is out of range; it must be an integer in [1, 256]``.
Only plain ASCII decimal numbers are read: Python's ``int`` and ``float`` also take ``1_2`` and
fullwidth digits, and ``float`` takes ``nan`` and ``inf``, none of which a user means as a number.
"""

import argparse
import numbers
import re
import unicodedata

from planner.plan_fields import UNSEEN_CATEGORIES
from robot_model.gouge import MIN_WIDTH_MM
from robot_model.values import MAX_SEED, a_type, shown

_INTEGER = re.compile(r"[+-]?[0-9]+", re.ASCII)
_DECIMAL = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?", re.ASCII)

MAX_WORKERS = 256
"""Processes a command may start: far more than a machine's cores is a typing error, not a plan."""


class number:
    """An argparse type: an integer or a finite decimal in ``[low, high]``, or ``(low, high]`` if ``above``.

    Examples
    --------
    >>> number(int, 1, 8)("3")
    3
    >>> number(float, 0, 5, "mm", above=True)("0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: 0 is out of range; it must be a number of mm in (0, 5]
    >>> number(int, 0, 9)("1_2")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: '1_2' is not an integer written in decimal digits; it must be an integer in [0, 9]
    """

    def __init__(self, kind, low, high, unit: str = "", above: bool = False):
        self.kind, self.low, self.high, self.unit, self.above = kind, low, high, unit, above
        self.__name__ = "integer" if kind is int else "number"   # what argparse calls it in its own messages

    @property
    def wanted(self) -> str:
        what = "an integer" if self.kind is int else f"a number{f' of {self.unit}' if self.unit else ''}"
        shown = (lambda v: f"{v:d}") if self.kind is int else (lambda v: f"{v:g}")
        return f"{what} in {'(' if self.above else '['}{shown(self.low)}, {shown(self.high)}]"

    def __call__(self, text: str):
        pattern = _INTEGER if self.kind is int else _DECIMAL
        if not isinstance(text, str) or not pattern.fullmatch(text.strip()):
            written = "an integer written in decimal digits" if self.kind is int else "a number written in decimal digits"
            raise argparse.ArgumentTypeError(f"{text!r} is not {written}; it must be {self.wanted}")
        value = self.kind(text.strip())
        too_low = value <= self.low if self.above else value < self.low
        if too_low or value > self.high:   # also a float too large to be finite (1e999 reads as inf)
            raise argparse.ArgumentTypeError(f"{text.strip()} is out of range; it must be {self.wanted}")
        return value

    def check(self, value, what: str, error):
        """``value``, given in Python rather than typed, held to the same range; ``error`` naming ``what``
        otherwise (a bool, a str, or a float where an integer is wanted, is refused too).

        >>> WORKERS.check(0, "workers", ValueError)
        Traceback (most recent call last):
        ...
        ValueError: workers is 0; it must be an integer in [1, 256]
        """
        kind = numbers.Integral if self.kind is int else numbers.Real
        if isinstance(value, bool) or not isinstance(value, kind):
            raise error(f"{what} is {shown(value)}, {a_type(value)}; it must be {self.wanted}")
        too_low = value <= self.low if self.above else value < self.low
        if not too_low and value <= self.high:   # false for NaN too
            return value
        raise error(f"{what} is {shown(value)}; it must be {self.wanted}")


WORKERS = number(int, 1, MAX_WORKERS)
SEED = number(int, 0, MAX_SEED)
PIXEL_MM = number(float, 0.01, 50.0, "mm")
"""A grid pixel: finer than 10 um is far below any gouge cut, coarser than 50 mm is no relief."""
DEPTH_MM = number(float, 0.0, 500.0, "mm", above=True)
TOOL_SPEED_MM_S = number(float, 0.0, 7000.0, "mm/s", above=True)
"""Up to RAPID's largest predefined speeddata, v7000."""
TIP_MM = number(float, -1000.0, 1000.0, "mm")
PLACE_MM = number(float, -10000.0, 10000.0, "mm")
BOARD_MM = number(float, 0.0, 5000.0, "mm", above=True)
THICKNESS_MM = number(float, 2.0, 1000.0, "mm", above=True)   # more than the 2 mm floor a cut leaves
ANGLE_DEG = number(float, -360.0, 360.0, "deg")
CLOCK_OFFSET_S = number(float, -3600.0, 3600.0, "s")
SPACING_MM = number(float, 0.01, 100.0, "mm")
"""Frame spacing of a recording: finer than 10 um is below any motion capture's precision."""
THRESHOLD_MM = number(float, 0.0, 50.0, "mm", above=True)
FORCE_N = number(float, 0.0, 10000.0, "N", above=True)
FOLDS = number(int, 2, 50)
STROKE_TIME_S = number(float, 0.0, 3600.0, "s", above=True)
WEIGHT = number(float, 0.0, 1e6)
FINISH_ALLOWANCE_MM = number(float, 0.0, 10.0, "mm", above=True)
"""Stock for the finishing pass: more than 10 mm is no finishing cut (the layout's deepest cut is 2.5 mm,
the default nets' deepest trained cut 3.4 mm)."""
FINISH_SCALLOP_MM = number(float, 0.0, 10.0, "mm", above=True)
"""The ridge between finishing strokes: at most the default gouge's 10 mm radius, where neighbouring
strokes stand a whole gouge width apart and no higher ridge is possible."""
MIN_CUT_MM = number(float, MIN_WIDTH_MM, 200.0, "mm")
"""The shortest cut planned: at least the narrowest gouge's width (1 mm), ``planner.passes.MIN_CUT_FLOOR_MM``,
which PassSettings holds it to (taken from robot_model here, which the parsers import anyway, not from the
planner), at most the 200 mm the training sessions' longest cuts run (nets/workshop/
sessions.py); a longer minimum leaves every stroke out."""
LABEL_MARGIN = number(float, 0.0, 20.0)
"""A designer label's margin in logits: 20 is a probability of 2e-9, beyond anything a net resolves."""
MODULE_LINES = number(int, 100, 10**8)
PORT = number(int, 0, 65535)
RATE_PER_MINUTE = number(int, 0, 10**6)
QUEUE = number(int, 1, 100000)
"""Jobs that may wait: at least 1 (ServiceSettings refuses 0, which Python's queue.Queue reads as no bound)."""
UPLOAD_MIB = number(float, 0.001, 4096.0, "MiB")
"""The largest upload: at least 0.001 MiB (1049 bytes, as the service counts whole bytes); a smaller one
rounds to no byte at all."""
JOB_TIME_S = number(float, 0.0, 86400.0, "s", above=True)
COUNT = number(int, 1, 10**6)
FRAMES = number(int, 1, 10**4)
MAX_LABEL_CHARACTERS = 100
"""The longest designer label read: a column name of the data (``rough_surface``), not a text."""


def label(text: str) -> str:
    """An argparse type: a designer label, a column name of the data: 1 to `MAX_LABEL_CHARACTERS`
    characters, none of them a control, format or separator character (``UNSEEN_CATEGORIES``), which
    every message naming the label would otherwise print to the terminal as they are.

    Examples
    --------
    >>> label("rough_surface")
    'rough_surface'
    >>> label("rough\x1b[2J")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: 'rough\\x1b[2J' holds the control character (U+001B) at character 5; a designer label is a column name of the data, printable text
    """
    if not 1 <= len(text) <= MAX_LABEL_CHARACTERS:
        shown = repr(text) if len(text) <= 40 else repr(text[:37]) + "..."
        raise argparse.ArgumentTypeError(f"{shown} is {len(text)} characters long; a designer label is a column name "
                                         f"of the data, 1 to {MAX_LABEL_CHARACTERS} characters")
    for k, character in enumerate(text):
        if unicodedata.category(character) in UNSEEN_CATEGORIES:
            raise argparse.ArgumentTypeError(f"{text!r} holds {unicodedata.name(character, 'the control character')} "
                                             f"(U+{ord(character):04X}) at character {k}; a designer label is a column "
                                             "name of the data, printable text")
    return text
