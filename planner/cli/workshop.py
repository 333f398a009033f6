"""``carve workshop``: a simulated recording session, written as a cut dataset."""

from pathlib import Path

import numpy as np

from nets.dataset import CutDataset, load_dataset, save_dataset
from nets.errors import NetsError
from nets.workshop.designer_labels import SIMULATED_DESIGNER_LABELS
from nets.workshop.sessions import DEFAULT_CUTS, DEFAULT_FRAMES_PER_CUT, SESSIONS, record_session
from nets.workshop.species import SPECIES
from nets.workshop.woods import draw_wood
from nets.workshop.workshop import Workshop
from nets.workshop.commands import MAX_FRAMES
from planner.cli.wood_options import add_wood_seed_option
from planner.cli import ranges
from robot_model.files import refuse_output_over_inputs

MAX_SESSION_FRAMES = MAX_FRAMES
"""Rows (cuts x frames) one session may write: about 1.4 GB of CSV, which load_dataset still reads (its
limit is MAX_DATASET_BYTES), simulated in some three minutes. --cuts and --frames are each bounded, but
their product is what the arrays are allocated for."""


def add_parser(commands):
    parser = commands.add_parser(
        "workshop", help="simulate a recording session in the virtual workshop",
        description="Simulate one of the paper's recording sessions in the virtual workshop and "
                    "write its cut dataset (contract 1) to --out. Reads --human for the robot "
                    "session's domain (without it, a default human session is simulated first). "
                    "--wood-seed records on a drawn wood of the species instead of its nominal one. "
                    "All data it writes is simulated.")
    parser.add_argument("--session", required=True, choices=SESSIONS,
                        help="human: a skilled carver; robot: exploration inside a human dataset's "
                             "domain; robot-only: an arbitrary wide range")
    parser.add_argument("--cuts", type=ranges.COUNT, default=None,
                        help="number of cuts (default: " + ", ".join(f"{k} {v}" for k, v in DEFAULT_CUTS.items()) + ")")
    parser.add_argument("--frames", type=ranges.FRAMES, default=DEFAULT_FRAMES_PER_CUT,
                        help=f"target frames per cut (default {DEFAULT_FRAMES_PER_CUT})")
    parser.add_argument("--seed", type=ranges.SEED, default=0, help="fixes the wood, the choices and the noise")
    parser.add_argument("--species", default="lime", choices=sorted(SPECIES), help="wood species (default lime)")
    add_wood_seed_option(parser, "record on wood N of the species, its constants drawn from N, and add a wood_seed "
                                 "column (default: the species' nominal wood, no column)")
    parser.add_argument("--human", metavar="FILE.csv", help="human dataset whose domain the robot session explores")
    parser.add_argument("--designer-labels", nargs="+", default=(), choices=sorted(SIMULATED_DESIGNER_LABELS),
                        metavar="LABEL",
                        help="simulated designer labels to add as extra 0/1 columns (known: "
                             + ", ".join(sorted(SIMULATED_DESIGNER_LABELS)) + "; default none)")
    parser.add_argument("--out", required=True, metavar="FILE.csv", help="where to write the dataset")
    parser.set_defaults(run=run)


def run(args):
    suffix = Path(args.out).suffix
    if suffix.lower() != ".csv":   # carve target picks its format by the suffix; a dataset has one format
        raise NetsError(f"--out {args.out} ends in {suffix or 'no suffix'}; a cut dataset is written as CSV "
                        "(contract 1): give a file ending in .csv")
    repeated = [name for k, name in enumerate(args.designer_labels) if name in args.designer_labels[:k]]
    if repeated:   # each label is one column, so a repeat would be dropped without a word
        raise NetsError(f"--designer-labels names {repeated[0]!r} twice; each label is one column: give it once")
    if args.human and args.session != "robot":
        raise NetsError(f"--human is only used by the robot session, not by {args.session!r}")
    cuts = DEFAULT_CUTS[args.session] if args.cuts is None else args.cuts
    if cuts * args.frames > MAX_SESSION_FRAMES:
        raise NetsError(f"--cuts {cuts} x --frames {args.frames} is {cuts * args.frames} frames; a session may write "
                        f"at most {MAX_SESSION_FRAMES} frames (rows): give fewer cuts or frames")
    refuse_output_over_inputs(args.out, [args.human], NetsError)
    human = load_dataset(args.human) if args.human else None
    workshop = Workshop.of_wood(draw_wood(args.species, args.wood_seed), seed=args.seed)
    data = record_session(args.session, workshop, args.cuts, args.frames, args.seed, human=human,
                          designer_labels=tuple(args.designer_labels))
    if args.wood_seed is not None:
        columns = {name: data[name] for name in data.column_names}
        data = CutDataset({**columns, "wood_seed": np.full(len(data), args.wood_seed)}, source=data.source)
    path = save_dataset(data, args.out)
    labelled = "".join(f"; {name} on {int(data[name].sum())} frames" for name in args.designer_labels)
    wood = "" if args.wood_seed is None else f"; {args.species} wood {args.wood_seed}"
    print(f"wrote {data.n_cuts} simulated {args.session} cuts ({len(data)} frames) to {path}{labelled}{wood}")

