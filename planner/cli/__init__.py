"""The ``carve`` command line (contract 5): one subcommand per module of this package.

Every failure ends with one line on standard error and a non-zero exit status; the
project's own errors (:class:`robot_model.errors.CarvingError`) and file-system errors are
reported by their message, never by a traceback.
"""

import argparse
import sys

from planner.cli import batch, check_rapid, dataset, demo, evaluate, import_recording, paper, plan, rapid, reconstruct, serve, target, train, workshop
from robot_model.errors import CarvingError

SUBCOMMANDS = (demo, workshop, dataset, import_recording, train, paper, target, plan, evaluate, rapid, check_rapid, reconstruct, serve, batch)
EXIT_BAD_INPUT = 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="carve",
        description="Toolpath planning for robotic wood carving with a gouge. Results on the "
                    "virtual workshop are simulated.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")
    for module in SUBCOMMANDS:
        module.add_parser(commands)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args) or 0
    except CarvingError as error:
        print(f"carve {args.command}: {error}", file=sys.stderr)
    except OSError as error:
        target = f" {error.filename!r}" if error.filename else ""
        print(f"carve {args.command}: cannot use{target}: {error.strerror or error}", file=sys.stderr)
    except KeyboardInterrupt:
        print(f"carve {args.command}: interrupted", file=sys.stderr)
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
