"""One line of each form for rapidchecker: its grammar costs about 0.1 s per robtarget.

rapidchecker parses a module with pyparsing; a robtarget's nested array of 18 numbers takes it
about 4 000 parser calls, a move a few hundred (profiled: a 2 270-frame plan's three modules,
600 s of a 609 s ``check-rapid``). Its verdict on a one-line data declaration or move depends
on the line's form and its place only:

- the grammar reads digits as a class (numbers and identifiers alike are regular expressions
  over ``[0-9]``, and no reserved word holds a digit), so lines that differ only in their runs
  of digits are read alike; so are numbers with and without a minus sign (a signed number is a
  number wherever one may stand), and declarations that differ only in the name they declare
  (any identifier; the project's reader refuses a reserved word or a bad name on every line);
- such a line is a whole declaration or statement (one ``;``, at its end, and no string or
  comment that could hide another), and stands alone in its section (``ZeroOrMore`` of
  declarations, of statements), so leaving it out changes nothing around it;
- inside one unbroken run of such lines nothing changes the indentation the grammar expects.

The same holds for a call of a routine without arguments (``Cut0001;``, a whole statement), and a
whole-line comment the grammar skips as it skips a blank line.

So within each run rapidchecker sees the first line of each form, and the others are blanked
(their lines kept, so that every line number it reports is still the file's). The same holds one
level up: a routine stands alone in its module's ``ZeroOrMore`` of routines, and one whose lines,
so reduced, have the forms of an earlier routine's in the same order (its name, like every
identifier, differing in digits only; its whole-line comments in their text, which the grammar
reads to the end of the line whatever it holds; blank lines, which it skips) is read as that one
was, so it is blanked too (a plan's cuts: 185 routines of a few forms in the demo's module). Every line is
still read, in full, by the project's own reader, and the whitespace check sees the file as is.
"""

import re

from planner.rapid.syntax import RESERVED_WORDS

_ONE_LINER = re.compile(r"^ *(?:(?:(?:LOCAL|TASK) +)?(?:CONST|VAR|PERS) +\w+ +\w+ *:=|Move(?:L|J|C|AbsJ) )"
                        r"[^;!\"'%]*; *$|^ *(?P<call>[A-Za-z]\w*) *; *$")
"""A one-line declaration, move, or call of a routine without arguments (``Cut0001;``; a reserved word is
no call, ``_one_liner``)."""
_WHOLE_LINE_COMMENT = re.compile(r"^[ \t]*!.*$", re.MULTILINE)
_DIGITS = re.compile(r"\d+")
_SIGN = re.compile(r"(?<=[\[, ])-(?=\d)")
_DECLARED_NAME = re.compile(r"^( *(?:(?:LOCAL|TASK) +)?(?:CONST|VAR|PERS) +\w+ +)\w+")
GRAMMAR_SECONDS = {"declaration": 0.1, "move": 0.005, "call": 0.005}
"""rapidchecker's grammar per one-line form it is given: a robtarget's nested array takes about 4 000 parser
calls (0.1 s), a move a few hundred (the 636-frame plan of BENCHMARKS.md: 3.35 s for 17 declaration forms and
about 700 moves, one run of moves per cut), a call as much (2,000 calls of a cut, each given: 9 s)."""
MAX_GRAMMAR_SECONDS = 60.0
"""The grammar's time a module may ask, so estimated: carve rapid's modules (at most 5,000 lines each) ask
at most about 30 s; past it the module is refused, not half checked (``too_many_forms``)."""


def first_of_each_form(text: str) -> tuple:
    """``text`` with every one-line declaration, move or call blanked whose form an earlier one of its run had,
    and the count blanked; every whole-line comment blanked too (not counted).

    Examples
    --------
    >>> lines = ["MODULE m", "  CONST num a1 := 12;", "  CONST num a2 := 345;", "  CONST num b := 1.5;",
    ...          "  PROC main()", "    CONST num a3 := 6;", "  ENDPROC", "ENDMODULE"]
    >>> reduced, blanked = first_of_each_form("\\n".join(lines))
    >>> reduced.split("\\n"), blanked
    (['MODULE m', '  CONST num a1 := 12;', '', '  CONST num b := 1.5;', '  PROC main()', '    CONST num a3 := 6;', '  ENDPROC', 'ENDMODULE'], 1)
    """
    seen, out, blanked = set(), [], 0
    # A whole-line comment is blanked first, in one pass: the grammar skips comments as it skips blank lines,
    # and a module of millions of them (a valid 56 MB one) took its parse minutes. It still ends a run.
    for line in _WHOLE_LINE_COMMENT.sub("!", text).split("\n"):
        if line == "!":
            seen = set()
            out.append("")
            continue
        if not _one_liner(line):
            if line.strip():
                seen = set()   # a run ends at any other line: the place, and so the indentation wanted, may change
            out.append(line)
            continue
        form = _DIGITS.sub("0", _SIGN.sub("", _DECLARED_NAME.sub(r"\1n", line)))
        if form in seen:
            out.append("")
            blanked += 1
        else:
            seen.add(form)
            out.append(line)
    blanked += _blank_repeated_routines(out)
    return "\n".join(out), blanked


_ROUTINE_START = re.compile(r"^ *(?:LOCAL +)?(?:PROC|FUNC|TRAP)\b")
_ROUTINE_END = re.compile(r"^ *END(?:PROC|FUNC|TRAP)\b")
_COMMENT_LINE = re.compile(r"^( *)!.*$")


def _blank_repeated_routines(lines: list) -> int:
    """Blank, in place, every routine of ``lines`` whose non-blank lines have the forms of an earlier
    routine's, in order; returns the number of lines blanked."""
    seen, blanked, start = set(), 0, None
    for k, line in enumerate(lines):
        if not line:   # a blank line (a blanked one, a comment's) neither opens nor closes a routine
            continue
        if start is None:
            start = k if _ROUTINE_START.match(line) else None
            continue
        if _ROUTINE_START.match(line):   # a routine opened inside another: leave both to the grammar
            start = None
            continue
        if not _ROUTINE_END.match(line):
            continue
        form = tuple(_line_form(text) for text in lines[start:k + 1] if text.strip())
        if form in seen:
            blanked += sum(1 for text in lines[start:k + 1] if text)
            lines[start:k + 1] = [""] * (k + 1 - start)
        else:
            seen.add(form)
        start = None
    return blanked


def _one_liner(line: str) -> bool:
    """Whether ``line`` is a one-line declaration, move or call (``_ONE_LINER``), a call named other than a
    reserved word (``ENDPROC;`` would end a routine, so change what the grammar expects after it)."""
    found = _ONE_LINER.match(line)
    return bool(found) and (found["call"] is None or found["call"].upper() not in RESERVED_WORDS)


def _line_form(line: str) -> str:
    """A routine's line with what the grammar reads alike made alike: its digits, a whole-line comment's
    text, and, in a one-line declaration or move (where a minus can only sign a number), its signs."""
    if _one_liner(line):
        return _DIGITS.sub("0", _SIGN.sub("", _DECLARED_NAME.sub(r"\1n", line)))
    return _DIGITS.sub("0", _COMMENT_LINE.sub(r"\1!", line))


def too_many_forms(reduced: str, path_name: str) -> str | None:
    """Why the grammar check is not run on a module whose reduced text would take it longer than
    MAX_GRAMMAR_SECONDS, or None."""
    found = [_ONE_LINER.match(line) for line in reduced.split("\n") if line and _one_liner(line)]
    calls = sum(1 for line in found if line["call"] is not None)
    moves = sum(1 for line in found if line["call"] is None and line.group().lstrip().startswith("Move"))
    declarations = len(found) - moves - calls
    seconds = GRAMMAR_SECONDS["declaration"] * declarations + GRAMMAR_SECONDS["move"] * moves \
        + GRAMMAR_SECONDS["call"] * calls
    if seconds <= MAX_GRAMMAR_SECONDS:
        return None
    counted = f"{declarations} declarations" + (f", {calls} calls and" if calls else " and") + f" {moves} moves"
    return (f"{path_name}: {counted} of distinct forms, about {seconds:.0f} s of "
            f"rapidchecker's grammar, more than the {MAX_GRAMMAR_SECONDS:g} s a module may ask: split the module "
            "(carve rapid's modules ask at most about 30 s)")
