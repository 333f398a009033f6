"""``carve demo``: the main job on the embedded defaults, end to end.

The shipped model bundle plans the built-in rosette on a 300 x 200 mm lime board; the plan is
carved on the virtual workshop (simulated) and compared with the target, timed on the
IRB 1600, written as RAPID and re-checked, and summed up in an HTML report.
"""

import json
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from planner.errors import PlannerError

from robot_model.files import atomic_output, refuse_unprintable_name
from planner.cli import ranges

DEMO_TARGET = "pattern:rosette"


def add_parser(commands):
    parser = commands.add_parser(
        "demo", help="run the main job on the embedded defaults, end to end",
        description=f"Plan {DEMO_TARGET} with the model bundle shipped with the package, carve the plan on the virtual "
                    "workshop (simulated) and compare it with the target, time it on the IRB 1600 (toppra, ruckig), "
                    "write it as RAPID and re-check the module, and write an HTML report. Reads nothing; writes into "
                    "--out: plan.json, evaluation.json, timing.json, carving.mod, report.html with its figures, "
                    "carved.glb.")
    parser.add_argument("--out", default="carve-out", metavar="DIR", help="output folder (default ./carve-out)")
    parser.add_argument("--workers", type=ranges.WORKERS, default=None, help="processes for planning (default: all cores)")
    parser.set_defaults(run=run)


def run(args):
    from planner.api import load_bundle, plan_target
    from planner.motion import time_plan
    from planner.report import write_report

    refuse_unprintable_name(args.out, PlannerError)
    out = Path(args.out)
    if out.exists() and not out.is_dir():   # mkdir would say only "File exists"
        raise PlannerError(f"--out {out} is a file, not a folder; the demo writes its plan, program and report "
                           "into a folder (created if missing)")
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    step = lambda text: print(f"[{time.perf_counter() - start:5.1f} s] {text}", flush=True)
    bundle = load_bundle()
    step(f"planning {DEMO_TARGET} with the shipped bundle (learned NLP)")
    carving = plan_target(DEMO_TARGET, workers=args.workers, progress=True)
    outputs = {"plan": carving.save(out / "plan.json")}
    # The RAPID module is written from the plan alone and re-checked from the file, so it goes to a
    # process of its own while this one carves, times and reports (2.3 of the demo's 5 s after planning).
    beside = ProcessPoolExecutor(1) if (args.workers or os.cpu_count() or 1) > 1 else None
    rapid = beside.submit(_write_and_check_rapid, carving.plan, out / "carving.mod") if beside else None
    if beside:
        step("writing RAPID and checking it, beside the rest")
    step("carving the plan on the virtual workshop (simulated)")
    evaluation, carved = carving.carve_on_workshop()
    outputs["evaluation"] = _write_json(out / "evaluation.json", evaluation.to_dict())
    step("timing the plan on the IRB 1600")
    timing = time_plan(carving.plan)
    outputs["timing"] = _write_json(out / "timing.json", timing.to_dict())
    if not beside:
        step("writing RAPID and checking it")
        rapid_cuts, rapid_passed = _write_and_check_rapid(carving.plan, out / "carving.mod")
    step("writing the report")
    times = {"cutting": timing.cutting_s, "air_moves": timing.air_s, "total": timing.total_s}
    paths = write_report(carving, evaluation, carved, bundle, out, timing=times)
    if beside:
        with beside:
            rapid_cuts, rapid_passed = rapid.result()
    outputs["rapid"] = out / "carving.mod"
    outputs |= {"report": paths["html"], "carved mesh": paths["glb"]}
    s = evaluation.surface
    print()
    print(f"{DEMO_TARGET}: {len(carving.plan.cuts)} cuts in {len(carving.plan.passes())} passes, "
          f"{carving.plan.n_frames} frames")
    print(f"on the virtual workshop (simulated): region RMSE {s['region_rmse_mm']:.3f} mm (board "
          f"{s['rmse_mm']:.3f} mm), {100 * s['region_within_fraction']:.1f} % of the region within "
          f"{s['band_mm']:g} mm, coverage {100 * s['coverage']:.1f} %, largest overcut {s['max_overcut_mm']:.2f} mm, "
          f"{evaluation.tool_damaging_frames} tool-damaging frames, {s['removed_volume_mm3'] / 1000:.1f} of "
          f"{s['target_volume_mm3'] / 1000:.1f} cm^3 removed")
    if evaluation.belief is not None:
        belief = evaluation.belief
        print(f"the plan's own prediction: region RMSE {belief['region_rmse_mm']:.3f} mm against the target (planning "
              f"error), {belief['belief_vs_carved_region_rmse_mm']:.3f} mm against the workshop's carving (model error)")
    print(f"on the IRB 1600: cycle time {timing.total_s:.1f} s (cutting {timing.cutting_s:.1f} s, air "
          f"{timing.air_s:.1f} s), {len(timing.problems)} timing notes; RAPID: {rapid_cuts} cuts, "
          f"check-rapid {'passed' if rapid_passed else 'FAILED'}")
    for name, path in outputs.items():
        print(f"  {name:<12} {path}")
    step("done")


def _write_and_check_rapid(plan, path) -> tuple:
    """Write the plan's RAPID module to ``path`` and re-check it: (its number of cuts, whether the check passed)."""
    from planner.rapid.checker import check_rapid
    from planner.rapid.writer import write_rapid

    program = write_rapid(plan, path)
    return len(program.cuts), check_rapid(path).is_success()


def _write_json(path, data) -> Path:
    with atomic_output(path, encoding="utf-8") as file:
        json.dump(data, file, indent=1, allow_nan=False)
    return path
