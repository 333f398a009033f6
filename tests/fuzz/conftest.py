"""Prints how many inputs each reader was given and refused; writes them where FUZZ_COUNTS_JSON names a file."""

import json
import os

from fuzz_harness import REFUSED, TRIED


def pytest_terminal_summary(terminalreporter):
    if not TRIED:
        return
    terminalreporter.section("fuzzing: inputs tried per reader")
    terminalreporter.write_line(f"{'reader':40s} {'tried':>7s} {'refused':>7s}")
    counts = {reader: {"tried": count, "refused": REFUSED[reader]} for reader, count in sorted(TRIED.items())}
    for reader, count in counts.items():
        terminalreporter.write_line(f"{reader:40s} {count['tried']:7d} {count['refused']:7d}")
    if os.environ.get("FUZZ_COUNTS_JSON"):
        with open(os.environ["FUZZ_COUNTS_JSON"], "w", encoding="utf-8") as file:
            json.dump(counts, file, indent=1)
