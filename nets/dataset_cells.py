"""Rows and cells of a cut dataset, for the rules of contract 1 and of its extra columns alike.

Where rows are (for refusals), the refusal of the first row that breaks a rule, and which text
prints as itself. :mod:`nets.dataset_rules` checks the contract's columns with them and
:mod:`nets.dataset_extras` the extra columns, so that both refuse in the same words.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from nets.errors import DatasetError

PRINTABLE_TEXT = "text without control or format characters (NUL, line breaks, tabs, escapes, direction overrides)"
"""The rule for every text cell, in the words of a refusal."""

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
#: Unicode categories never printed as themselves: controls, format characters (U+202E, U+200B,
#: U+FEFF, ...), line and paragraph separators (U+2028, U+2029).
HIDDEN_CATEGORIES = frozenset(("Cc", "Cf", "Zl", "Zp"))


@dataclass(frozen=True)
class Where:
    """Where rows are, for refusals: ``" (line 18 of runs.csv)"`` or ``" of <memory>"``."""

    source: str
    lines: np.ndarray | None = None  # file line of each row, where the rows came from a file

    def of(self, *rows: int) -> str:
        if self.lines is None:
            return f" of {self.source}"
        noun = "line" if len(rows) == 1 else "lines"
        return f" ({noun} {' and '.join(str(self.lines[row]) for row in rows)} of {self.source})"


def refuse_first(ok: np.ndarray, message: Callable[[int], str]) -> None:
    """Raise for the first row where ``ok`` is False, counting the other rows that break it."""
    bad = np.flatnonzero(~ok)
    if bad.size:
        more = bad.size - 1
        rows = "rows break" if more > 1 else "row breaks"
        suffix = f" ({more} more {rows} this rule)" if more else ""
        raise DatasetError(message(int(bad[0])) + suffix)


def hidden_characters(text: str) -> bool:
    """Whether ``text`` holds a character that is not printed as itself; ASCII text takes one regex.

    Examples
    --------
    >>> hidden_characters("robot"), hidden_characters("rob\\x1b[31mot"), hidden_characters("c\\u202e0")
    (False, True, True)
    """
    if _CONTROL.search(text) is not None:
        return True
    return not text.isascii() and any(unicodedata.category(character) in HIDDEN_CATEGORIES for character in text)


def printable_cells(text: np.ndarray) -> np.ndarray:
    """Which cells of an object array of ``str``, shape (n,), print as themselves; bool of shape (n,).

    A column that is all printable, as nearly every one is, is told by one join.
    """
    if not hidden_characters("".join(text)):
        return np.ones(len(text), bool)
    return ~np.fromiter((hidden_characters(value) for value in text), bool, len(text))


def spelling_twins(text: np.ndarray) -> tuple[int, int] | None:
    """The first two rows whose texts differ but are equal under Unicode NFC normalisation, or None.

    'c\u00e9' and 'ce\u0301' print alike ('cé') but compare unequal, so they would be two cuts
    (or sessions). An ASCII column, as nearly every one is, is told by one join.

    Examples
    --------
    >>> spelling_twins(np.array(["c\u00e9", "c1", "ce\u0301"], dtype=object))
    (0, 2)
    >>> spelling_twins(np.array(["c\u00e9", "c\u00e9"], dtype=object)) is None
    True
    """
    if "".join(text).isascii():
        return None
    first: dict[str, int] = {}
    for row, value in enumerate(text):
        seen = first.setdefault(unicodedata.normalize("NFC", value), row)
        if text[seen] != value:
            return seen, row
    return None


def plain_decimal_text(texts) -> bool:
    """Whether text cells hold only what a decimal number is written with: ASCII, no ``_``, no space.

    Python's ``float`` also reads ``1_2`` as 12, fullwidth or Arabic-Indic digits as theirs, and
    `` 12 `` as 12; a CSV cell holding them is a typing, encoding or export slip (a cell padded by
    hand, a separator of ", "), not a number, and is refused rather than read as one. Checked once
    over the whole column (one join), so that a clean file pays almost nothing.
    """
    joined = "".join(texts)
    return joined.isascii() and "_" not in joined and not any(c.isspace() for c in joined)
