"""What the layout alone allows: every bench pattern carved by the ideal gouge along its own layout.

Run: ``.venv/bin/python bench/bench_ideal_layout.py [--pixel-mm 2]``.

``targets.layout.lay_out`` lays each pattern out as the planners do and assumes every frame is
carved exactly as commanded by a gouge of the ideal section (no wood, no nets). Its region RMSE
(target deeper than 0.1 mm) is the floor a plan of that layout reaches at this pixel size and
frame spacing: whatever the nets know, a planner that keeps the layout does no better. Set beside
``bench_woods.py``'s Boolean plans on a wood whose cuts come out as commanded, it says how much of
the Boolean error is the wood's and how much the layout's. Geometry only: nothing simulated.
"""

import argparse

import numpy as np

from bench_woods import BOARD_MM, PATTERNS
from targets.board import Board
from targets.layout import LayoutSettings, lay_out
from targets.metrics import REGION_TOLERANCE_MM
from targets.patterns import pattern


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pixel-mm", type=float, default=2.0)
    args = parser.parse_args()
    print(f"ideal gouge along each pattern's layout, {BOARD_MM[0]:g} x {BOARD_MM[1]:g} mm at {args.pixel_mm:g} mm pixels")
    print("| pattern | region RMSE | within 0.5 mm | passes | strokes |")
    print("|---|---:|---:|---:|---:|")
    for name in PATTERNS:
        target = pattern(name, pixel_mm=args.pixel_mm, board=Board(*BOARD_MM, 40.0))
        layout = lay_out(target, settings=LayoutSettings())
        region = target.depth_mm > REGION_TOLERANCE_MM
        error = (layout.carved.depth_mm - target.depth_mm)[region]
        print(f"| {name} | {np.sqrt(np.mean(error ** 2)):.3f} mm | {100 * np.mean(np.abs(error) <= 0.5):.1f} % | "
              f"{len(layout.passes)} | {len(layout.strokes)} |", flush=True)


if __name__ == "__main__":
    main()
