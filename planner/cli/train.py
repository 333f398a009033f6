"""``carve train``: cross-validate and train the nets, and write a model bundle."""

import sys

from nets.bundle import check_bundle_folder
from nets.dataset import CutDataset, check_folds, load_dataset
from nets.errors import NetsError
from robot_model.files import file_sha256, refuse_output_over_inputs
from planner.cli import ranges

#: The exit status of a run stopped by Ctrl-C, as a shell reports it.
EXIT_INTERRUPTED = 130


def add_parser(commands):
    parser = commands.add_parser(
        "train", help="train the nets on cut datasets and write a model bundle",
        description="Read one or more cut datasets (contract 1), cross-validate the forward net, "
                    "the classifiers and the inverse net with K folds grouped by cut (printing the "
                    "paper's table: MAE or accuracy and SD across folds), fit each as an ensemble on "
                    "all the data, and write the model bundle (contract 4) to --out. With --labels, "
                    "extra 0/1 columns of the data (designer labels, such as rough_surface) are "
                    "learned too, by a designer net cross-validated like the classifiers. Every fold and net "
                    "is kept as it finishes in .DIR.training beside --out, so that a run interrupted (Ctrl-C, a "
                    "kill) and started again with the same data and options fits only what it had not finished; "
                    "that folder goes once the bundle is written.")
    parser.add_argument("--data", nargs="+", required=True, metavar="FILE.csv", help="cut datasets to train on")
    parser.add_argument("--out", required=True, metavar="DIR", help="the bundle folder to write")
    parser.add_argument("--folds", type=ranges.FOLDS, default=5, help="cross-validation folds (default 5, as the paper)")
    parser.add_argument("--seed", type=ranges.SEED, default=0, help="seeds the folds and the networks")
    parser.add_argument("--labels", nargs="+", default=(), type=ranges.label, metavar="LABEL",
                        help="extra 0/1 columns of the data to learn as designer labels (every file must hold "
                             "them, with only 0 and 1)")
    parser.set_defaults(run=run)


def run(args):
    # Checked before any data is read or any folder made: a run refused late would leave its checkpoints.
    check_bundle_folder(args.out)
    refuse_output_over_inputs(args.out, args.data, NetsError, folder=True)
    # torch loads only for the subcommands that train
    from nets.checkpoints import TrainingCheckpoints, staging_folder
    from nets.training import BUNDLE_RECIPES, check_training_data, designer_recipe, format_scores, train_bundle

    recipes = BUNDLE_RECIPES + ((designer_recipe(args.labels),) if args.labels else ())
    datasets = [load_dataset(path) for path in args.data]
    for dataset in datasets:   # checked file by file, so that a refusal names the file's own row
        for label in args.labels:
            dataset.label(label)
    data = CutDataset.concat(datasets)
    check_folds(data, args.folds)
    # Before the checkpoint folder is made: a refusal here is a refusal of every rerun, which nothing kept would help.
    check_training_data(data, recipes, args.folds, args.seed)
    files = [(str(path), file_sha256(path)) for path in args.data]
    checkpoints = TrainingCheckpoints(staging_folder(args.out)).open()   # an unwritable place fails before training
    try:
        report = train_bundle(data, recipes, n_folds=args.folds, seed=args.seed, files=files, checkpoints=checkpoints)
    except KeyboardInterrupt:
        print(f"carve train: interrupted; {checkpoints.kept()} folds and nets are kept "
              f"in {checkpoints.folder}: run the same command again to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    if checkpoints.reused:
        print(f"resumed: {len(checkpoints.reused)} folds and nets read back from {checkpoints.folder}")
    print(f"cross-validation, {args.folds} folds grouped by cut, on {len(data)} frames of {data.n_cuts} cuts")
    print(format_scores(report.scores))
    path = report.bundle.save(args.out)
    checkpoints.remove()
    print(f"wrote model bundle {path}")

