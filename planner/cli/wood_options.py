"""The ``--wood-seed`` option that ``carve workshop``, ``carve plan`` and ``carve evaluate`` share."""

from nets.workshop.woods import WOOD_SEED_MAX
from planner.cli.ranges import number


def add_wood_seed_option(parser, help_text: str) -> None:
    parser.add_argument("--wood-seed", type=wood_seed, default=None, metavar="N",
                        help=f"{help_text} (0 to {WOOD_SEED_MAX}; docs/workshop.md, 'A family of woods')")


wood_seed = number(int, 0, WOOD_SEED_MAX)
"""A wood seed from the command line, an integer in decimal digits from 0 to WOOD_SEED_MAX."""
