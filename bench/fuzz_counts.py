"""How many inputs the fuzz tests give each reader, and how many it refused: a table for the README.

Run: ``.venv/bin/python bench/fuzz_counts.py`` (the tests of ``tests/fuzz/`` as ``make test`` runs
them, slow ones included: a few minutes on two cores), or with ``--long`` for ten times the inputs
(``HYPOTHESIS_PROFILE=long``; hours rather than minutes). Every input either loaded or was refused with the
project's own error in one line; a failure of that property fails the run, and no table is printed.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--long", action="store_true", help="ten times the inputs (HYPOTHESIS_PROFILE=long)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        counts_path = Path(folder) / "counts.json"
        environment = dict(os.environ, FUZZ_COUNTS_JSON=str(counts_path))
        if args.long:
            environment["HYPOTHESIS_PROFILE"] = "long"
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "pytest", "tests/fuzz", "-q", "-p", "no:cacheprovider"],
                              cwd=ROOT, env=environment)
        seconds = time.perf_counter() - start
        if done.returncode != 0:
            sys.exit(f"the fuzz tests failed (exit {done.returncode}); no counts")
        counts = json.loads(counts_path.read_text())
    print(f"{sum(c['tried'] for c in counts.values())} inputs in {seconds:.0f} s"
          f"{' (HYPOTHESIS_PROFILE=long)' if args.long else ''}")
    print("| reader | inputs tried | refused with the reason | loaded |")
    print("|---|---|---|---|")
    for reader, count in counts.items():
        print(f"| {reader} | {count['tried']} | {count['refused']} | {count['tried'] - count['refused']} |")


if __name__ == "__main__":
    main()
