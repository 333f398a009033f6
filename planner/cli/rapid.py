"""``carve rapid``: check a plan on the robot and write it as an offline RAPID program."""

import re
from pathlib import Path

from planner.errors import PlannerError
from planner.plan import Plan
from planner.rapid.reader import MODULE_SUFFIX
from planner.rapid.syntax import MODULE_NAME_RULE, module_name_problem
from planner.rapid.writer import ISO_REDUCED_SPEED_MM_S, RapidSettings, write_rapid
from planner.cli.robot_options import add_robot_options, cell_overrides, robot_cell
from planner.cli import ranges
from robot_model.files import refuse_output_over_inputs, refuse_unprintable_name


def add_parser(commands):
    parser = commands.add_parser(
        "rapid", help="check a plan on the IRB 1600 and write it as an offline ABB RAPID program",
        description="Read a plan (contract 2), solve every frame, approach and retract with the robot's inverse "
                    "kinematics (reach, joint ranges, singularities, wrist flips), join cuts by a joint move or, where "
                    "it would swing the tool near the board, up, across and down through via targets, and check every "
                    "feed against the tool-speed limit; if all pass, write the program to --out: one module, or "
                    "when longer than --max-lines, FILE.mod (data and main) with parts FILE_2.mod, FILE_3.mod, ... "
                    "(older parts beyond them are removed). Speeds are the plan's feeds, rounded down to 0.1 mm/s. "
                    "On any problem nothing is written. The plan is then timed (toppra for the cuts, ruckig for the "
                    "air moves) and its cycle time printed, with every frame the joints hold below its planned feed.")
    parser.add_argument("plan", metavar="PLAN.json")
    parser.add_argument("--out", required=True, metavar="FILE.mod", help="where to write the program")
    add_robot_options(parser, allow_none=False)
    parser.add_argument("--max-speed-mm-s", type=ranges.TOOL_SPEED_MM_S, default=ISO_REDUCED_SPEED_MM_S,
                        help="tool-speed limit for every move (default: ISO 10218-1's reduced speed, 250 mm/s)")
    parser.add_argument("--max-lines", type=ranges.MODULE_LINES, default=RapidSettings.max_lines,
                        help="longest module written (lines) before the program is split")
    parser.set_defaults(run=run)


def run(args):
    refuse_unprintable_name(args.out, PlannerError)   # before the suffix's refusal, which names it
    refuse_overwriting_plan(args.plan, args.out)
    if Path(args.out).suffix.lower() != MODULE_SUFFIX:   # what check-rapid reads, and what a controller loads
        raise PlannerError(f"--out {args.out} is not named {MODULE_SUFFIX}; the program is written as a RAPID "
                           f"module, FILE{MODULE_SUFFIX} (parts FILE_2{MODULE_SUFFIX}, ...), as check-rapid and a "
                           "controller's module loader read it (a .prg or .sys is another kind of file)")
    problem = module_name_problem(Path(args.out).stem)
    if problem:   # before the plan is read and solved
        raise PlannerError(f"--out {args.out} cannot name the module, which is named after the file: {problem}; "
                           f"{MODULE_NAME_RULE}: give another --out")
    plan = Plan.load(args.plan)
    air = min(RapidSettings.air_speed_mm_s, args.max_speed_mm_s)   # a lower limit slows the air moves too
    settings = RapidSettings(max_speed_mm_s=args.max_speed_mm_s, air_speed_mm_s=air, max_lines=args.max_lines)
    cell = robot_cell(args, plan.robot)
    program = write_rapid(plan, args.out, robot=cell.robot, workobject=cell.workobject, settings=settings)
    n_frames = sum(len(cut.trans_mm) - 2 for cut in program.cuts)
    parts = f" in {len(program.modules)} modules" if len(program.modules) > 1 else ""
    lifted = sum(bool(cut.entry) for cut in program.cuts)
    over = f"; {lifted} move(s) between cuts go over a transfer height, clear of the board" if lifted else ""
    print(f"wrote {Path(args.out)}{parts}: {len(program.cuts)} cuts, {n_frames} frames on {program.robot}, "
          f"every target in reach and limits{over}")
    for note in plan.reading_notes:
        print(f"  plan: {note}")
    for line in cell_overrides(args, plan.robot):
        print(f"  cell: {line}")
    from planner.motion import time_plan

    timing = time_plan(plan, robot=cell.robot, workobject=cell.workobject)
    print(f"cycle time {timing.total_s:.1f} s: cutting {timing.cutting_s:.1f} s, air {timing.air_s:.1f} s")
    for problem in timing.problems:
        print(f"  timing: {problem}")


def refuse_overwriting_plan(plan, out) -> None:
    """Refuse an --out whose program would replace the plan: the plan itself, or a file named as one of the
    program's parts (``FILE_2.mod``, ...), which the writer writes over or removes as a stale part."""
    refuse_output_over_inputs(out, [plan], PlannerError)
    plan, out = Path(plan), Path(out)
    part = re.fullmatch(rf"{re.escape(out.stem)}_([0-9]+){re.escape(out.suffix)}", plan.name)
    if part and int(part[1]) >= 2 and plan.resolve().parent == out.resolve().parent:
        raise PlannerError(f"plan {plan} is named as part {int(part[1])} of the program --out {out}, which the "
                           "writer writes over or removes: give another --out")
