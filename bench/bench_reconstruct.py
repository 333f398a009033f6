"""Reconstruction on workshop round trips: how closely carve reconstruct recovers known cuts.

Run: ``.venv/bin/python bench/bench_reconstruct.py [--cuts 80] [--per-board 4]``.

Cuts with known commands are carried out on the virtual workshop (simulated wood and gouge),
their realised grooves carved into 400 x 300 mm boards at 0.5 mm (``--per-board`` cuts apiece,
well apart), and each board is reconstructed with the shipped bundle. Two draws of commands:

1. ``held out``: the clean cuts of the training sessions recorded again with another seed
   (seed 1; the bundle was trained on seed 0), the kind of cut the inverse net's
   cross-validation speaks for, but never seen by it;
2. ``domain``: uniform in the bundle's domain box and inside its domain of validity (tool angle
   19 to 73 deg), much of it where the training data holds few clean cuts.

Per draw: the tool angle's error (per cut, the mean over its frames of |recovered - commanded|)
and the commanded length's, as MAE with two SDs: over cuts, and over five equal groups of cuts
(what a 5-fold cross-validation's SD is, as the paper's and the bundle's are); the same for the
inverse net given the workshop's exact outcomes instead of the heightfield (what measuring the
groove costs); how many cuts were missed, found twice, or found running the wrong way; and the
reconstruction time per cut. All results are simulated; the paper's figures are the paper's.
"""

import argparse
import time

import numpy as np

from nets.default_bundle import default_training_data, load_default_bundle
from nets.features import INVERSE
from planner.reconstruct import reconstruct
from planner.reconstruct.round_trip import DatasetDraw, DomainDraw, carve_on_workshop, compare, random_cuts
from targets.board import Board

PAPER = {"tool_angle_deg": (1.69, 0.42), "target_length_mm": (3.37, 1.23)}
"""The paper's reconstruction errors (section 4): MAE and SD of its reversed network."""
BOARD = Board(400.0, 300.0)
FOLDS = 5
ANGLE_BANDS_DEG = ((18.0, 30.0), (30.0, 40.0), (40.0, 75.0))


def round_trips(draws, n_cuts, per_board, bundle, seed0):
    """Cut errors, net-on-truth errors, counts and reconstruction time over boards until ``n_cuts``."""
    inverse = bundle["inverse"]
    errors, exact, counts, seconds = [], [], {"drawn": 0, "clean": 0, "missed": 0, "spurious": 0}, 0.0
    seed = seed0
    while len(errors) < n_cuts:
        carved = carve_on_workshop(random_cuts(draws, per_board, seed, board=BOARD), seed=seed)
        seed += 1
        counts["drawn"] += carved.drawn
        counts["clean"] += len(carved.commanded.cuts)
        if not carved.commanded.cuts:
            continue
        start = time.perf_counter()
        found = reconstruct(carved.heightfield, bundle)
        seconds += time.perf_counter() - start
        cut_errors, missed, spurious = compare(carved.commanded, found.plan)
        counts["missed"] += len(missed)
        counts["spurious"] += spurious
        errors += cut_errors
        for cut, truth in zip(carved.commanded.cuts, carved.outcomes):
            if cut.id in missed:
                continue
            exact.append(_net_on_truth(inverse, cut, truth))
    return errors[:n_cuts], exact[:n_cuts], counts, seconds / max(counts["clean"], 1)


def _net_on_truth(inverse, cut, truth):
    """The inverse net's tool angle and length errors for one cut, given the workshop's exact outcomes,
    smoothed per cut as ``planner.reconstruct.recover`` smooths them."""
    n = len(cut.frames)
    s = np.array([f["s_mm"] for f in cut.frames])
    inputs = {"depth_mm": truth["depth_mm"], "width_mm": truth["width_mm"],
              "length_mm": np.full(n, truth["length_mm"]),
              "grain_angle_deg": np.full(n, cut.frames[0]["grain_angle_deg"]), "s_mm": s}
    answer = inverse.predict(np.column_stack([inputs[name] for name in inverse.inputs]))
    angle = np.polyval(np.polyfit(s, answer[:, 0], 1), s)
    commanded = np.array([f["tool_angle_deg"] for f in cut.frames])
    return float(np.mean(np.abs(angle - commanded))), float(np.median(answer[:, 1]) - cut.frames[0]["target_length_mm"])


def mae_sd(absolute):
    """(MAE, SD over cuts, SD over FOLDS equal groups of cuts)."""
    absolute = np.asarray(absolute, float)
    groups = [g.mean() for g in np.array_split(absolute, FOLDS)]
    return absolute.mean(), absolute.std(ddof=1), float(np.std(groups, ddof=1))


def row(label, values, unit):
    mae, sd_cuts, sd_groups = mae_sd(values)
    return f"| {label} | {mae:.2f} | {sd_cuts:.2f} | {sd_groups:.2f} | {unit} |"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cuts", type=int, default=80, help="cuts per draw")
    parser.add_argument("--per-board", type=int, default=4)
    args = parser.parse_args()
    bundle = load_default_bundle()
    cv = bundle.cv["inverse"]
    draws = {"held out": DatasetDraw(INVERSE.select(default_training_data(seed=1))), "domain": DomainDraw(bundle)}
    print(f"Paper (its reversed network, physical boards): tool angle {PAPER['tool_angle_deg'][0]} ± "
          f"{PAPER['tool_angle_deg'][1]} deg, input length {PAPER['target_length_mm'][0]} ± "
          f"{PAPER['target_length_mm'][1]} mm.")
    print(f"Bundle's inverse net, 5-fold CV per frame (simulated): tool angle {cv['tool_angle_deg']['mae']:.2f} ± "
          f"{cv['tool_angle_deg']['sd']:.2f} deg, input length {cv['target_length_mm']['mae']:.2f} ± "
          f"{cv['target_length_mm']['sd']:.2f} mm.\n")
    for offset, (name, draw) in enumerate(draws.items()):
        errors, exact, counts, per_cut_s = round_trips(draw, args.cuts, args.per_board, bundle, 1000 * (offset + 1))
        print(f"## {name}: {len(errors)} cuts (simulated)\n")
        print(f"drawn {counts['drawn']}, clean {counts['clean']}, missed {counts['missed']}, found twice "
              f"{counts['spurious']}, reversed {sum(e.reversed for e in errors)}; reconstruction "
              f"{per_cut_s:.2f} s per cut\n")
        print("| quantity | MAE | SD over cuts | SD over 5 groups | unit |")
        print("|---|---:|---:|---:|---|")
        print(row("tool angle, reconstructed", [e.tool_angle_deg for e in errors], "deg"))
        print(row("tool angle, net on exact outcomes", [a for a, _ in exact], "deg"))
        print(row("input length, reconstructed", [abs(e.target_length_mm) for e in errors], "mm"))
        print(row("input length, net on exact outcomes", [abs(b) for _, b in exact], "mm"))
        print(row("commanded depth, reconstructed", [abs(e.target_depth_mm) for e in errors], "mm"))
        print(row("feed, reconstructed", [abs(e.feed_mm_s) for e in errors], "mm/s"))
        if name == "domain":
            print("\n| commanded tool angle (deg) | cuts | tool angle MAE (deg) | length MAE (mm) |")
            print("|---|---:|---:|---:|")
            for low, high in ANGLE_BANDS_DEG:
                band = [e for e in errors if low <= e.commanded_tool_angle_deg < high]
                if band:
                    angle = np.mean([e.tool_angle_deg for e in band])
                    length = np.mean([abs(e.target_length_mm) for e in band])
                    print(f"| {low:.0f} to {high:.0f} | {len(band)} | {angle:.2f} | {length:.2f} |")
        print()


if __name__ == "__main__":
    main()
