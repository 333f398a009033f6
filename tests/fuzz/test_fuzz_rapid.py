"""Fuzzing the RAPID reader and checker: mutated modules into ``parse_module`` and ``check_rapid``.

Each input starts as a module ``carve rapid`` wrote for a one-cut plan and is then changed:
lines deleted, repeated or swapped; numbers replaced by huge, NaN or oddly spelled ones; RAPID
keywords, symbols, strings, comments, control characters and over-long names inserted; a value
nested thousands of lists deep; the bytes damaged. The reader either parses or raises its own
``RapidSyntaxError`` naming the line; the checker always answers with a report (raising only
for a file it cannot read as text), every issue in one line.
"""

import re
import tempfile
from pathlib import Path

import pytest
from hypothesis import strategies as st

from fuzz_inputs import damaged
from fuzz_harness import assert_one_line, read_or_refuse, run_fuzz
from planner.plan import Cut, Plan
from planner.rapid.checker import check_rapid
from planner.rapid.reader import parse_module
from planner.rapid.writer import rapid_program

FRAMES = tuple({"x_mm": x, "y_mm": 100.0, "heading_deg": 0.0, "s_mm": x - 50.0, "grain_angle_deg": 0.0,
                "tool_angle_deg": 30.0, "depth_mm": 1.0, "feed_mm_s": 15.0, "target_length_mm": 20.0}
               for x in (50.0, 60.0, 70.0))
MODULE = rapid_program(Plan(board={}, tool={}, cuts=(Cut("c1", 0, FRAMES),)), "fuzz").modules[0]
NUMBER = re.compile(r"(?<![A-Za-z_\d.])-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?")
TOKENS = ["MoveJ", "MoveL", "IF", "WHILE", "FOR", ":=", "[", "]", "(", ")", ";", ",", "\\", '"', '"x"', '"a""b"',
          "!", "\n", "PROC", "ENDPROC", "MODULE", "ENDMODULE", "LOCAL", "VAR", "PERS", "TRUE", "main", "x" * 40,
          "\u00e9", "\x00", "\t", "\r", "-", "+", "1e999", "c0001_000", "vAir", "tGouge", "wBoard", "fine"]
AWKWARD_NUMBERS = ["1e999", "-1e999", "9E9", "3.5e38", "3.4e38", "1e-400", "00012", ".5", "5.", "-0", "0",
                   "1" + "0" * 400, "2.5", "-180", "1000000"]


@st.composite
def modules(draw):
    lines = MODULE.split("\n")
    for _ in range(draw(st.integers(0, 3))):
        k = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "repeat", "swap", "number", "insert", "deep"]))
        if kind == "delete":
            del lines[k]
        elif kind == "repeat":
            lines.insert(k, lines[k])
        elif kind == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[k], lines[j] = lines[j], lines[k]
        elif kind == "number" and NUMBER.search(lines[k]):
            found = list(NUMBER.finditer(lines[k]))
            match = found[draw(st.integers(0, len(found) - 1))]
            lines[k] = lines[k][:match.start()] + draw(st.sampled_from(AWKWARD_NUMBERS)) + lines[k][match.end():]
        elif kind == "insert":
            at = draw(st.integers(0, len(lines[k])))
            lines[k] = lines[k][:at] + " ".join(draw(st.lists(st.sampled_from(TOKENS), min_size=1, max_size=3))) \
                + lines[k][at:]
        elif kind == "deep" and "[" in lines[k]:
            depth = draw(st.sampled_from([3, 100, 5000]))
            lines[k] = lines[k].replace("[", "[" * depth, 1).replace("]", "]" * depth, 1)
        if not lines:
            break
    text = "\n".join(lines)
    return draw(damaged(text.encode("utf-8"), 2)) if draw(st.integers(0, 3)) == 0 else text.encode("utf-8")


def parse(data):
    text = data.decode("utf-8", errors="replace")
    read_or_refuse("RAPID module (parse_module)", lambda: parse_module(text, "fuzz.mod"))


def check(data):
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / "fuzz.mod"
        path.write_bytes(data)
        report, _ = read_or_refuse("RAPID program (check_rapid)", lambda: check_rapid(path))
    if report is not None:
        for issue in report.issues:
            assert_one_line("check_rapid", issue.message)
        assert_one_line("check_rapid", report.summary())


def test_the_unchanged_module_passes():
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / "fuzz.mod"
        path.write_text(MODULE)
        assert check_rapid(path).is_success(), check_rapid(path).summary()


def test_mutated_modules_parse_or_are_refused():
    run_fuzz(parse, 200, data=modules())


def test_mutated_modules_are_checked_or_refused():
    run_fuzz(check, 25, data=modules())


@pytest.mark.slow
def test_mutated_modules_more():
    run_fuzz(parse, 1500, data=modules())
    run_fuzz(check, 150, data=modules())
