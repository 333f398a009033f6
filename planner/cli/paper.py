"""``carve paper``: the paper's experiments on the virtual workshop, beside the paper's figures."""

from pathlib import Path

from planner.cli import ranges


def add_parser(commands):
    parser = commands.add_parser(
        "paper", help="rerun the paper's experiments on the virtual workshop",
        description="Simulate the paper's three recording sessions, cross-validate its nets (toolpath "
                    "generation, two-stage and robot-only forward nets, the event classifiers, the inverse "
                    "net) and write paper.md, paper.json, success_confusion.png and success_region.png to "
                    "--out, each simulated figure beside the paper's own. Reads nothing.")
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for the report")
    parser.add_argument("--seed", type=ranges.SEED, default=0, help="fixes the wood, the sessions and the nets")
    parser.add_argument("--folds", type=ranges.FOLDS, default=5, help="cross-validation folds (default 5)")
    parser.set_defaults(run=run)


def run(args):
    from nets.errors import NetsError
    from robot_model.files import file_in_the_way, refuse_unprintable_name

    refuse_unprintable_name(args.out, NetsError)
    # Before the sessions and the cross-validation (tens of seconds): a place the report cannot go is no run.
    out = Path(args.out)
    blocking = out if out.exists() and not out.is_dir() else file_in_the_way(out)
    if blocking is not None:
        raise NetsError(f"cannot create report folder {out}: {blocking} is a file, not a folder; give a folder "
                        "(created if missing)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise NetsError(f"cannot create report folder {out}: {error.strerror}") from None
    from nets.paper import run_paper_experiments  # torch and matplotlib load only when this runs
    from nets.paper_report import write_paper_report

    results = run_paper_experiments(seed=args.seed, n_folds=args.folds)
    paths = write_paper_report(results, args.out)
    print(f"The paper's experiments, simulated on the virtual workshop (seed {args.seed}):")
    print(f"  {'experiment':<48} {'quantity':<18} {'simulated':>16} {'paper':>16}")
    for e, q, u, m, s, pm, ps, _ in results.rows():
        paper = "" if pm is None else f"{pm:.2f} ± {ps:.2f}"
        print(f"  {e:<48} {q:<18} {f'{m:.2f} ± {s:.2f}':>16} {paper:>16} {u}")
    for name, path in paths.items():
        print(f"  {name:<10} {path}")
