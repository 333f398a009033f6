"""JSON from outside, read with its nesting bounded: every package's JSON reader goes through here.

Python's parser recurses once per level of arrays and objects, so a few kilobytes of ``[[[[...``
end in a RecursionError (or, in a server, an HTTP 500). No document of the project's contracts
nests more than a handful of levels, so :data:`MAX_JSON_DEPTH` is checked before parsing, by
regular expressions that run in C, not by a recursion that input could drive.
"""

import json
import re

MAX_JSON_DEPTH = 64
"""Levels of arrays and objects a JSON input may nest (a plan nests five)."""

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_NOT_BRACKET = re.compile(r"[^\[\]{}]+")
_INNERMOST = re.compile(r"\[\]|\{\}")


def nesting_exceeds(text: str, limit: int = MAX_JSON_DEPTH) -> bool:
    """Whether ``text`` nests arrays and objects deeper than ``limit`` (brackets inside strings not counted).

    Examples
    --------
    >>> nesting_exceeds('{"a": [[1, "[[["]]}', limit=3), nesting_exceeds("[" * 5 + "]" * 5, limit=4)
    (False, True)
    >>> nesting_exceeds("[" * 100_000), nesting_exceeds("{not json")
    (True, False)
    """
    brackets = _NOT_BRACKET.sub("", _STRING.sub("", text))
    for _ in range(limit):
        brackets, removed = _INNERMOST.subn("", brackets)
        if not brackets or not removed:
            break
    else:   # ``limit`` levels removed and a pair still left: one level more
        if _INNERMOST.search(brackets):
            return True
    # What is left does not close: more than ``limit`` openers the parser would still recurse
    # into; fewer, it reports where the document breaks.
    return brackets.count("[") + brackets.count("{") > limit


class _NotJsonNumber(Exception):
    pass


def _refuse_constant(name):
    raise _NotJsonNumber(name)


def load_json(text: str, what: str, error, allow_nan: bool = False):
    """``text`` parsed as JSON; ``error`` in one line naming ``what`` for JSON that is invalid, nests
    deeper than :data:`MAX_JSON_DEPTH`, or (unless ``allow_nan``, for a reader that checks every value
    itself) holds NaN or Infinity, which strict JSON has no word for.

    Examples
    --------
    >>> load_json('{"length_mm": 300}', "board", ValueError)
    {'length_mm': 300}
    >>> load_json("[" * 100 + "]" * 100, "board", ValueError)
    Traceback (most recent call last):
    ...
    ValueError: board nests arrays and objects deeper than 64 levels; no input of the project needs more than a few
    """
    if nesting_exceeds(text):
        raise error(f"{what} nests arrays and objects deeper than {MAX_JSON_DEPTH} levels; no input of the project "
                    "needs more than a few")
    try:
        return json.loads(text, parse_constant=None if allow_nan else _refuse_constant)
    except _NotJsonNumber as constant:
        raise error(f"{what} holds {constant}, which is not JSON; every number must be finite") from None
    # ValueError: also a number of more than 4300 digits, which Python will not read as an int
    except (TypeError, ValueError) as failure:
        raise error(f"{what} is not valid JSON: {failure}") from None
