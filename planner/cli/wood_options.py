"""The ``--wood-seed`` option that ``carve workshop``, ``carve plan`` and ``carve evaluate`` share."""

import argparse

from nets.workshop.woods import WOOD_SEED_MAX


def add_wood_seed_option(parser, help_text: str) -> None:
    parser.add_argument("--wood-seed", type=wood_seed, default=None, metavar="N",
                        help=f"{help_text} (0 to {WOOD_SEED_MAX}; docs/workshop.md, 'A family of woods')")


def wood_seed(text: str) -> int:
    """A wood seed from the command line, 0 to WOOD_SEED_MAX; argparse names the option in the refusal."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer; a wood seed is an integer in "
                                         f"[0, {WOOD_SEED_MAX}]") from None
    if not 0 <= value <= WOOD_SEED_MAX:
        raise argparse.ArgumentTypeError(f"{value} is out of range; a wood seed is an integer in [0, {WOOD_SEED_MAX}]")
    return value
