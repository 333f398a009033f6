"""The header row of a cut dataset: a name for every column, each once, comma-separated, unpadded."""

from __future__ import annotations

from collections import Counter

from nets.dataset_rules import CONTRACT_COLUMNS, MAX_COLUMNS
from nets.errors import DatasetError


def check_header(header: list[str], source: str) -> None:
    """Refuse the header row ``header`` of the file ``source`` in one line when it breaks a rule: more
    columns than `MAX_COLUMNS`, its columns separated by another character than the comma, a name with
    space around it, a column without a name, or a name given twice. Each rule takes time linear in the
    number of columns, and the bound is checked before any row is read.

    Examples
    --------
    >>> check_header(["cut_id", " frame"], "runs.csv")
    Traceback (most recent call last):
    ...
    nets.errors.DatasetError: the header of runs.csv names column 2 ' frame', with space around the name; a \
column's name is written without it: 'frame'
    """
    if len(header) > MAX_COLUMNS:
        raise DatasetError(f"the header of {source} names {len(header)} columns; a cut dataset may have at most "
                           f"{MAX_COLUMNS} (contract 1's {len(CONTRACT_COLUMNS)} and the extras a frame is described "
                           "by); is it a table of another kind, or one saved transposed?")
    _check_delimiter(header, source)
    _check_unpadded(header, source)
    unnamed = [k for k, name in enumerate(header, start=1) if not name.strip()]
    if unnamed:   # a trailing comma on every line makes one; its cells would be kept as a column ''
        raise DatasetError(f"the header of {source} has no name for column {unnamed[0]} of {len(header)}"
                           f"{' (its last)' if unnamed[0] == len(header) else ''}; every column needs a name "
                           "(a comma at the end of each line makes an unnamed column)")
    repeated = sorted(name for name, count in Counter(header).items() if count > 1)
    if repeated:
        raise DatasetError(f"the header of {source} names column {repeated[0]!r} more "
                           "than once; every column needs a name of its own")


#: Separators of other CSV dialects, in the words of a refusal: a spreadsheet's tab-separated text, and the
#: semicolons of a locale whose decimal mark is the comma.
OTHER_DELIMITERS = {"\t": "tab", ";": "semicolon"}


def _check_delimiter(header: list[str], source: str) -> None:
    """Refuse a header that names contract 1's columns joined by another separator than the comma: read with
    commas it is one column, and the file would be refused as missing every column it has."""
    if set(CONTRACT_COLUMNS) <= {name.strip() for name in header}:   # comma-separated, if padded
        return
    for delimiter, name in OTHER_DELIMITERS.items():
        names = {part.strip() for field in header for part in field.split(delimiter)}
        if set(CONTRACT_COLUMNS) <= names:
            raise DatasetError(f"the header of {source} names contract 1's columns separated by {name}s "
                               f"({delimiter!r}); a cut dataset is comma-separated (save it as CSV with commas, "
                               "and a point as the decimal mark)")


def _check_unpadded(header: list[str], source: str) -> None:
    """Refuse a header cell with space around its name, as a number padded with spaces is refused: read
    stripped, ' force_n' would pass for a column the file does not spell (a separator of ', ' pads every
    name after the first)."""
    padded = [(k, name) for k, name in enumerate(header, start=1) if name.strip() and name != name.strip()]
    if padded:
        k, name = padded[0]
        more = f" ({len(padded) - 1} more padded)" if len(padded) > 1 else ""
        raise DatasetError(f"the header of {source} names column {k} {name!r}, with space around the name{more}; "
                           f"a column's name is written without it: {name.strip()!r}")
