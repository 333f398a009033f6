"""``carve plan``: plan a target into a plan (contract 2)."""

from pathlib import Path

from planner.cli.robot_options import add_robot_options, robot_cell
from planner.panel import PLANNERS, PanelSettings, plan_panel
from targets.io import load_target


def add_parser(commands):
    parser = commands.add_parser(
        "plan", help="plan a target: passes of gouge strokes with tool angle, depth and feed per frame",
        description="Read a target (contract 3) and a model bundle (contract 4; the shipped bundle if --models is not "
                    "given), lay it out in passes of strokes, choose every frame's tool angle, depth and feed (the "
                    "learned NLP, or a baseline with --planner), check every stroke on the robot (--robot, --board-origin-mm, "
                    "--board-yaw-deg) and re-plan it inside the tool angles the robot reaches, and write the plan "
                    "(contract 2) as JSON to --out.")
    parser.add_argument("--target", required=True, metavar="TARGET", help="a target file or pattern:NAME")
    parser.add_argument("--models", metavar="DIR", help="a model bundle (default: the one shipped with the package)")
    parser.add_argument("--out", required=True, metavar="PLAN.json", help="where to write the plan")
    parser.add_argument("--pixel-mm", type=float, default=None, help="grid pixel size in mm (patterns default to 0.5)")
    parser.add_argument("--depth-mm", type=float, default=None, help="full-scale depth of a PNG, or a pattern's depth (mm)")
    parser.add_argument("--planner", choices=PLANNERS, default="learned",
                        help="learned (the NLP with the nets), boolean (ideal gouge, constant angle and feed), or "
                             "constant (the human session's median angle and feed)")
    parser.add_argument("--workers", type=int, default=None, help="processes for the learned planner (default: all cores)")
    add_robot_options(parser, allow_none=True)
    parser.set_defaults(run=run)


def run(args):
    from nets.bundle import ModelBundle
    from nets.default_bundle import DEFAULT_BUNDLE_DIR

    if not Path(args.out).parent.is_dir():
        from planner.errors import PlannerError

        raise PlannerError(f"cannot write plan {args.out}: folder {Path(args.out).parent} does not exist")
    target = load_target(args.target, pixel_mm=args.pixel_mm, depth_mm=args.depth_mm)
    bundle = ModelBundle.load(args.models or DEFAULT_BUNDLE_DIR) if args.planner != "boolean" else None
    settings = PanelSettings(workers=args.workers, robot=robot_cell(args))
    result = plan_panel(target, args.planner, bundle, settings)
    path = result.plan.save(args.out)
    plan = result.plan
    actions = {}
    for note in plan.notes:
        actions[note["action"]] = actions.get(note["action"], 0) + 1
    summary = ", ".join(f"{n} {a}" for a, n in sorted(actions.items())) or "none"
    print(f"wrote {path}: {args.planner} plan, {len(plan.cuts)} cuts in {len(plan.passes())} passes, {plan.n_frames} "
          f"frames; strokes not planned as laid out: {summary}")
