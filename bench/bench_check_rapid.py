"""What rapidchecker's grammar costs in ``check-rapid``: the whole module against one line of each form.

Run: ``.venv/bin/python bench/bench_check_rapid.py [--pattern flutes] [--pixel-mm 2]``.

A Boolean plan of a built-in pattern is written as RAPID; rapidchecker's ``check_format`` then
parses each module twice in the same run: as written (what ``check-rapid`` did before) and with
``planner.rapid.same_form.first_of_each_form`` (what it does now). Both must give the same
verdict; the table gives the seconds of each and their ratio, and the whole ``check_rapid``.
"""

import argparse
import tempfile
import time
import warnings
from pathlib import Path

from planner.panel import PanelSettings, plan_panel
from planner.rapid.checker import check_rapid
from planner.rapid.same_form import first_of_each_form
from planner.rapid.writer import write_rapid
from targets.patterns import pattern


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pattern", default="flutes")
    parser.add_argument("--pixel-mm", type=float, default=2.0)
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from rapidchecker.check import check_format
    plan = plan_panel(pattern(args.pattern, pixel_mm=args.pixel_mm), "boolean", None,
                      PanelSettings(workers=1, progress=False)).plan
    path = Path(tempfile.mkdtemp()) / "bench.mod"
    program = write_rapid(plan, path)
    print(f"{args.pattern} at {args.pixel_mm:g} mm (Boolean plan): {len(plan.cuts)} cuts, {plan.n_frames} frames, "
          f"{len(program.modules)} module(s)")
    whole_s = reduced_s = 0.0
    for text in program.modules:
        start = time.perf_counter()
        whole = [str(e) for e in check_format(text)]
        whole_s += time.perf_counter() - start
        start = time.perf_counter()
        reduced_text, blanked = first_of_each_form(text)
        reduced = [str(e) for e in check_format(reduced_text)]
        reduced_s += time.perf_counter() - start
        assert reduced == whole, (whole, reduced)
        print(f"  {text.count(chr(10))} lines, {blanked} left out of the grammar's parse; same verdict: {whole or 'passes'}")
    start = time.perf_counter()
    report = check_rapid(path)
    check_s = time.perf_counter() - start
    print("| rapidchecker on the whole module (s) | one line of each form (s) | ratio | check_rapid now (s) |")
    print("|---:|---:|---:|---:|")
    print(f"| {whole_s:.1f} | {reduced_s:.2f} | {whole_s / reduced_s:.0f} | {check_s:.1f} ({'passed' if report.is_success() else 'FAILED'}) |")


if __name__ == "__main__":
    main()
