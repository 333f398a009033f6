"""How far a fixed cut carries across the family of woods (all simulated).

Run: ``.venv/bin/python bench/bench_woods_family.py [--seeds 12]``; it takes a few seconds and
prints the Markdown table of docs/workshop.md ("A family of woods").

For each of lime, pine and oak, the nominal wood and wood seeds 0 to N - 1
(:func:`nets.workshop.draw_wood`): the mean carved depth (every frame, entry included) of 20
straight cuts of 20 frames, 30 deg tool angle, 20 mm/s, 2 mm commanded depth, 100 mm long,
with the grain and across it, on board 0 of workshop seed 0
(:func:`nets.workshop.woods.fixed_cut_depth_mm`). A wood is **close** where the cut with the
grain comes out within 0.15 mm of its 2 mm command (fixed geometry is then a strong
baseline), **far** where it is off by 0.5 mm or more.
"""

import argparse

from nets.workshop import draw_wood
from nets.workshop.woods import fixed_cuts

SPECIES = ("lime", "pine", "oak")
COMMANDED_MM = 2.0
CLOSE_MM, FAR_MM = 0.15, 0.5
FRAMES_PER_CUT = 20


def verdict(error_mm: float) -> str:
    if abs(error_mm) <= CLOSE_MM:
        return "close"
    return "far" if abs(error_mm) >= FAR_MM else ""


def measured(wood, grain_angle_deg):
    """(mean depth in mm, cuts that stalled) of the fixed cuts at one grain angle."""
    out = fixed_cuts(wood, grain_angle_deg=grain_angle_deg, target_depth_mm=COMMANDED_MM,
                     frames_per_cut=FRAMES_PER_CUT)
    stalled = int(out.tool_damaging.reshape(-1, FRAMES_PER_CUT).any(axis=1).sum())
    return float(out.depth_mm.mean()), stalled


def rows(n_seeds: int):
    """(species, wood, c0, (with-grain depth, stalls), (across depth, stalls), verdict) per wood."""
    for species in SPECIES:
        for seed in (None, *range(n_seeds)):
            wood = draw_wood(species, seed)
            with_grain, across = measured(wood, 0.0), measured(wood, 90.0)
            yield (species, "nominal" if seed is None else str(seed), wood.model.neutral_clearance_deg, with_grain,
                   across, verdict(with_grain[0] - COMMANDED_MM))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=12, help="wood seeds 0 to N - 1 per species (default 12)")
    args = parser.parse_args()
    print("| species | wood seed | c0 (deg) | depth with the grain (mm) | depth across (mm) | with the grain |")
    print("|---|---|---|---|---|---|")
    tally = {}
    shown = lambda depth, stalled: f"{depth:.2f}" + (f" ({stalled} of 20 cuts stall)" if stalled else "")
    for species, wood, c0, with_grain, across, word in rows(args.seeds):
        print(f"| {species} | {wood} | {c0:.1f} | {shown(*with_grain)} | {shown(*across)} | {word} |")
        if wood != "nominal":
            counts = tally.setdefault(species, {"close": 0, "far": 0})
            if word:
                counts[word] += 1
    for species, counts in tally.items():
        print(f"{species}: {counts['close']} close, {counts['far']} far of {args.seeds} drawn woods (simulated)")


if __name__ == "__main__":
    main()
