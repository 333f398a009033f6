"""JSON from outside, read with its nesting bounded: every package's JSON reader goes through here.

No document of the project's contracts nests more than a handful of levels, so one that nests more
than :data:`MAX_JSON_DEPTH` is refused. Python's C parser guards its own recursion (a few kilobytes
of ``[[[[...`` raise RecursionError, caught here, not a crash or an HTTP 500), and what it returns
is measured by a loop, not a recursion that input could drive. Both are linear in the input: a
regular expression that skipped strings before parsing (the earlier check) backtracked on an
unclosed string of escaped quotes, quadratic in its length (an outside probe's 200 kB plan ran
past two minutes, its 200 MB one past 24 GB of memory).

A UTF-8 byte-order mark before the document (Windows Notepad writes one) is skipped, as RFC 8259 allows
a parser to and as the project's CSV readers (``utf-8-sig``) skip it.

A key given twice in one object is refused too: Python keeps the last, other readers the first, so
``{"depth_mm": 50, "depth_mm": 1}`` would be one plan here and another in the workshop's tools.
"""

import json
import re

MAX_JSON_DEPTH = 64
"""Levels of arrays and objects a JSON input may nest (a plan nests five)."""
MAX_INT_DIGITS = 1000
"""Digits a JSON integer may have: far past any number of the project's contracts (the longest, a wood
seed, has 20), and below Python's own limit on reading an int (4300 by default, an interpreter setting),
so that a longer one is refused here, in these words, whatever that setting is."""


def nesting_depth(data) -> int:
    """Levels of arrays and objects in parsed JSON (0 for a bare value), by a loop over a stack.

    Examples
    --------
    >>> nesting_depth({"a": [[1, "[[["]]}), nesting_depth([[[[[]]]]]), nesting_depth(3)
    (3, 5, 0)
    """
    deepest, stack = 0, [(data, 1)]
    while stack:
        value, level = stack.pop()
        children = value.values() if isinstance(value, dict) else value if isinstance(value, list) else None
        if children is None:
            continue
        deepest = max(deepest, level)
        stack.extend((child, level + 1) for child in children if isinstance(child, (dict, list)))
    return deepest


class _NotJsonNumber(Exception):
    pass


class _TooManyDigits(Exception):
    pass


def _bounded_int(digits: str) -> int:
    if len(digits.lstrip("-")) > MAX_INT_DIGITS:
        raise _TooManyDigits(digits)
    return int(digits)


def _too_many_digits(text: str, digits: str, what: str) -> str:
    """The refusal of an integer of too many ``digits``, placed by line and column: the first run of
    digits in ``text`` that is that integer (the parser reads in order, so it is the one it reached)."""
    place = ""
    for run in re.finditer(r"-?[0-9]+", text):   # linear: each run is matched once
        if run.group() == digits:
            line, line_start = text.count("\n", 0, run.start()) + 1, text.rfind("\n", 0, run.start()) + 1
            place = f" at line {line}, column {run.start() - line_start + 1}"
            break
    return (f"{what} holds an integer of {len(digits.lstrip('-'))} digits{place} ({digits[:12]}...); a number may "
            f"have at most {MAX_INT_DIGITS} digits")


def _refuse_constant(name):
    raise _NotJsonNumber(name)


def load_json(text: str, what: str, error, allow_nan: bool = False):
    """``text`` parsed as JSON, a byte-order mark before it skipped; ``error`` in one line naming ``what``
    for JSON that is invalid, nests deeper than :data:`MAX_JSON_DEPTH`, holds a key twice in one object
    (naming the key and the object's path), or (unless ``allow_nan``, for a reader that checks every value
    itself) holds NaN or Infinity, which strict JSON has no word for, or an integer of more than
    :data:`MAX_INT_DIGITS` digits.

    Examples
    --------
    >>> load_json('{"length_mm": 300}', "board", ValueError)
    {'length_mm': 300}
    >>> load_json("[" * 100 + "]" * 100, "board", ValueError)
    Traceback (most recent call last):
    ...
    ValueError: board nests arrays and objects deeper than 64 levels; no input of the project needs more than a few
    >>> try:
    ...     load_json('{"cuts": [{"depth_mm": 50, "depth_mm": 1}]}', "plan", ValueError)
    ... except ValueError as refused:
    ...     print(str(refused).split(";")[0])
    plan has the key 'depth_mm' twice in cuts[0]
    """
    text = text.removeprefix("\ufeff")
    too_deep = f"{what} nests arrays and objects deeper than {MAX_JSON_DEPTH} levels; no input of the project needs " \
               "more than a few"
    repeated = []   # (the first object that holds a key twice, that key)

    def unique_keys(pairs):
        item = dict(pairs)
        if len(item) < len(pairs) and not repeated:
            keys = [key for key, _ in pairs]
            repeated.append((item, next(key for k, key in enumerate(keys) if key in keys[:k])))
        return item

    try:
        data = json.loads(text, parse_constant=None if allow_nan else _refuse_constant, object_pairs_hook=unique_keys,
                          parse_int=_bounded_int)
    except RecursionError:   # the C parser's own guard, far past MAX_JSON_DEPTH
        raise error(too_deep) from None
    except _NotJsonNumber as constant:
        raise error(f"{what} holds {constant}, which is not JSON; every number must be finite") from None
    except _TooManyDigits as long:
        raise error(_too_many_digits(text, str(long), what)) from None
    except (TypeError, ValueError) as failure:
        raise error(f"{what} is not valid JSON: {failure}") from None
    if nesting_depth(data) > MAX_JSON_DEPTH:
        raise error(too_deep)
    if repeated:
        item, key = repeated[0]
        shown = repr(key) if len(repr(key)) <= 40 else repr(key)[:37] + "..."
        raise error(f"{what} has the key {shown} twice in {_path_to(data, item)}; a key may appear once in an "
                    "object (JSON readers differ on which one counts)")
    return data


def _path_to(data, item) -> str:
    """Where ``item`` sits in ``data``, e.g. ``cuts[0].frames[2]`` (``its top level`` for ``data``); a loop,
    not a recursion, over what :func:`nesting_depth` has already bounded."""
    stack = [(data, "")]
    while stack:
        value, path = stack.pop()
        if value is item:
            path = path.lstrip(".") or "its top level"
            return path if len(path) <= 80 else path[:77] + "..."
        if isinstance(value, dict):
            stack.extend((child, f"{path}.{key if key.isidentifier() else repr(key)}") for key, child in value.items())
        elif isinstance(value, list):
            stack.extend((child, f"{path}[{k}]") for k, child in enumerate(value))
    return "an object"
