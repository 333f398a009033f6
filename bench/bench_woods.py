"""Plans across woods the defaults were never tuned on: learned against Boolean and constant (simulated).

Run: ``.venv/bin/python bench/bench_woods.py [--quick] [--pixel-mm 1] [--bundles DIR] [--out FILE.json]``.

For each drawn wood (``nets.workshop.draw_wood``: a species plus perturbed constants), the paper's
three sessions are recorded on that wood, a bundle is trained on them (``carve train``'s
``train_bundle``, 5 folds), and every pattern is planned three ways on a board of that wood
(its ``wood_seed`` in the plan) and carved on the same wood. Per wood and pattern the table
gives, inside the target region (target deeper than 0.1 mm): region RMSE of the learned,
Boolean and constant plans, learned / the better of the two, the learned plan's belief against
what the wood carved (model error), coverage, share within 0.5 mm, tool-damaging frames, and
removal per minute of cutting, learned / the better baseline's. Everything is simulated.

The woods mix ones where a fixed 30 deg, 20 mm/s cut comes out close to its command (geometry
is a strong baseline there) and ones where it does not (docs/workshop.md, "A family of woods").
Trained bundles are kept in ``--bundles`` and reused when the wood's data has not changed.
"""

import argparse
import hashlib
import json
import time
from pathlib import Path

import numpy as np

from nets.bundle import ModelBundle
from nets.default_bundle import default_training_data
from nets.training import BUNDLE_RECIPES, dataset_sha256, train_bundle
from planner.evaluate import evaluate_plan
from planner.panel import PanelSettings, plan_panel
from targets.board import Board
from targets.patterns import pattern

WOODS = (("lime", 1), ("lime", 3), ("pine", 3), ("oak", 1), ("oak", 5))
"""Two woods where a fixed 30 deg cut holds its depth (lime 1, oak 1) and three where it does not."""
PATTERNS = ("flutes", "waves", "scallops", "rosette", "dish", "terraces", "groove")
QUICK = {"woods": (("lime", 3), ("oak", 1)), "patterns": ("flutes", "dish", "groove")}


def bundle_for(species, wood_seed, cache: Path):
    data = default_training_data(species=species, wood_seed=wood_seed)
    # The recipes are in the key too: a bundle trained by other recipes is not this one.
    digest = hashlib.sha256((dataset_sha256(data) + repr(BUNDLE_RECIPES)).encode()).hexdigest()[:16]
    folder = cache / f"{species}-{wood_seed}-{digest}"
    if (folder / "manifest.json").exists():
        return ModelBundle.load(folder), 0.0
    start = time.perf_counter()
    report = train_bundle(data, seed=0, progress=False)
    folder.parent.mkdir(parents=True, exist_ok=True)
    report.bundle.save(folder)
    return report.bundle, time.perf_counter() - start


BOARD_MM = (240.0, 160.0)
"""The board of every case (the size an outside probe of the planner used)."""


def run_case(species, wood_seed, name, bundle, pixel_mm, workers):
    board = Board(*BOARD_MM, 40.0, species=species, wood_seed=wood_seed)
    target = pattern(name, pixel_mm=pixel_mm, board=board)
    row = {"species": species, "wood_seed": wood_seed, "pattern": name}
    for planner in ("learned", "boolean", "constant"):
        start = time.perf_counter()
        result = plan_panel(target, planner, bundle, PanelSettings(workers=workers, progress=False))
        plan_s = time.perf_counter() - start
        evaluation, _ = evaluate_plan(result.plan, target)
        s = evaluation.surface
        belief = evaluation.belief or {}
        row[planner] = {"region_rmse_mm": s["region_rmse_mm"], "within": s["region_within_fraction"],
                        "short": s["region_short_fraction"], "over": s["region_over_fraction"],
                        "coverage": s["coverage"], "damaging": evaluation.tool_damaging_frames,
                        "removal_per_minute_mm3": evaluation.removal_per_minute_mm3,
                        "belief_vs_carved_mm": belief.get("belief_vs_carved_region_rmse_mm"),
                        "belief_region_rmse_mm": belief.get("region_rmse_mm"), "plan_s": plan_s,
                        "cuts": len(result.plan.cuts),
                        "fallback": any(n.get("action") == "fallback" for n in result.plan.notes)}
    return row


def table(rows):
    lines = ["| wood | pattern | learned | Boolean | constant | learned / better | belief vs carved | coverage | "
             "within 0.5 mm | damaging | removal/min vs better |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        learned, boolean, constant = r["learned"], r["boolean"], r["constant"]
        better = min((boolean, constant), key=lambda b: b["region_rmse_mm"])
        ratio = learned["region_rmse_mm"] / better["region_rmse_mm"] if better["region_rmse_mm"] > 0 else np.inf
        speed = learned["removal_per_minute_mm3"] / better["removal_per_minute_mm3"]
        fallback = " (fallback)" if learned["fallback"] else ""
        believed = learned["belief_vs_carved_mm"]
        lines.append(f"| {r['species']} {r['wood_seed']} | {r['pattern']} | {learned['region_rmse_mm']:.3f}{fallback} | "
                     f"{boolean['region_rmse_mm']:.3f} | {constant['region_rmse_mm']:.3f} | {ratio:.2f} | "
                     f"{'-' if believed is None else f'{believed:.3f}'} | {100 * learned['coverage']:.1f} % | "
                     f"{100 * learned['within']:.1f} % | {learned['damaging']} | {speed:.2f} |")
    return "\n".join(lines)


def print_table(paths):
    """The table of rows that earlier runs wrote with --out, in one."""
    rows = [row for path in paths for row in json.loads(Path(path).read_text())]
    print(table(rows))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two woods and three patterns")
    parser.add_argument("--pixel-mm", type=float, default=1.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--bundles", type=Path, default=Path("/tmp/carve-bench-bundles"))
    parser.add_argument("--out", type=Path, default=None, help="write the rows as JSON too")
    parser.add_argument("--patterns", nargs="*", default=None)
    parser.add_argument("--woods", nargs="*", default=None, metavar="SPECIES:SEED", help="e.g. pine:3 oak:1")
    parser.add_argument("--table", nargs="+", type=Path, default=None, metavar="ROWS.json",
                        help="print the table of rows earlier runs wrote with --out, and run nothing")
    args = parser.parse_args()
    if args.table:
        return print_table(args.table)
    woods = QUICK["woods"] if args.quick else WOODS
    if args.woods:
        woods = tuple((text.split(":")[0], int(text.split(":")[1])) for text in args.woods)
    patterns = args.patterns or (QUICK["patterns"] if args.quick else PATTERNS)
    rows = []
    print(f"simulated: {len(woods)} woods x {len(patterns)} patterns on {BOARD_MM[0]:g} x {BOARD_MM[1]:g} mm boards "
          f"at {args.pixel_mm:g} mm pixels")
    for species, wood_seed in woods:
        bundle, train_s = bundle_for(species, wood_seed, args.bundles)
        print(f"{species} wood {wood_seed}: bundle trained in {train_s:.0f} s (0 = reused)", flush=True)
        for name in patterns:
            rows.append(run_case(species, wood_seed, name, bundle, args.pixel_mm, args.workers))
            if args.out is not None:   # after every case, so that a long run stopped part-way keeps its rows
                args.out.write_text(json.dumps(rows, indent=1))
            r = rows[-1]
            print(f"  {name}: learned {r['learned']['region_rmse_mm']:.3f} boolean {r['boolean']['region_rmse_mm']:.3f} "
                  f"constant {r['constant']['region_rmse_mm']:.3f} mm, within {100 * r['learned']['within']:.1f} %, "
                  f"damaging {r['learned']['damaging']}, planned in {r['learned']['plan_s']:.0f} s", flush=True)
    print(table(rows))


if __name__ == "__main__":
    main()
