"""Where a stroke's IPOPT solve starts: the inverse net's proposal alone, or with a first look.

Run: ``PYTHONPATH=bench .venv/bin/python bench/bench_stroke_starts.py [--models DIR ...]``. The
strokes are the ones the learned planner asks for on the demo (``pattern:rosette``, the shipped
bundle, robot check on), captured once; each is then solved, per bundle given, in two schedules,
one after the other in the same process:

- ``before``: the inverse net's start with IPOPT's full budget, then the carver's start;
- ``now`` (``LearnedPlanner.solve_from_starts``): the inverse net's start for
  ``FIRST_LOOK_ITERATIONS``, on from where it stopped if that point is feasible, else the carver's
  start, then the inverse net's start with the full budget.

Times are sums over the strokes and their ratio (same run, same strokes). Plans and nets are on
the virtual workshop's data (simulated).

With ``--neighbour CHAIN``: each stroke planned whole (``LearnedPlanner.plan``) from the inverse net's
proposal, and again from its neighbour's solution (the stroke before it in the order the panel lays
them out, its commands taken at the same share of the stroke's length), chains of CHAIN strokes
starting afresh, as a worker would plan a chain; interleaved stroke by stroke.
"""

import argparse
import time

import numpy as np

from planner.api import load_bundle, plan_target
from planner.strategies import FIRST_LOOK_ITERATIONS, LearnedPlanner, _StrokeClock


def captured_requests() -> list:
    """The stroke requests the learned planner solves on the demo, in the order it asks."""
    requests, plan = [], LearnedPlanner.plan

    def recording(self, request):
        requests.append(request)
        return plan(self, request)

    LearnedPlanner.plan = recording
    try:
        plan_target("pattern:rosette", workers=1, progress=False)
    finally:
        LearnedPlanner.plan = plan
    return requests


def solved(planner, request, schedule) -> tuple:
    """(solved, seconds, objective) of the first start in ``schedule`` that converges (the planner's
    own ``solve_from_starts`` when ``schedule`` is None)."""
    proposed, start = planner.warm_start(request), time.perf_counter()
    if schedule is None:
        solution = planner.solve_from_starts(request, planner.constraints, proposed, _StrokeClock(float("inf")))
        return solution.success, time.perf_counter() - start, solution.objective if solution.success else np.nan
    for from_inverse, max_iterations in schedule:
        problem = planner.problem(request.n_frames, max_iterations=max_iterations)
        solution = problem.solve(request, warm_start=proposed if from_inverse else None)
        if solution.success:
            return True, time.perf_counter() - start, solution.objective
    return False, time.perf_counter() - start, np.nan


class _FromNeighbour(LearnedPlanner):
    """The learned planner, proposing the neighbour's commands where it has one."""

    neighbour = None

    def warm_start(self, request):
        if self.neighbour is None:
            return super().warm_start(request)
        shares, commands = self.neighbour
        return tuple(np.interp(_shares(request), shares, values) for values in commands)


def _shares(request):
    s = np.asarray(request.s_mm)
    return (s - s[0]) / max(s[-1] - s[0], 1e-9)


def neighbour_starts(requests, bundle, chain: int):
    own, from_neighbour = LearnedPlanner(bundle), _FromNeighbour(bundle)
    for planner in (own, from_neighbour):   # the problems built before the clock runs
        planner.plan(requests[0])
    seconds, frames, iterations = np.zeros(2), np.zeros(2, int), np.zeros(2, int)
    for k, request in enumerate(requests):
        if k % chain == 0:
            from_neighbour.neighbour = None
        for column, planner in enumerate((own, from_neighbour)):
            start = time.perf_counter()
            pieces = planner.plan(request)
            seconds[column] += time.perf_counter() - start
            frames[column] += sum(p.frames.size for p in pieces if p.planned)
            iterations[column] += sum(p.planned.iterations for p in pieces if p.planned)
        whole = [p.planned for p in pieces if p.planned is not None and p.frames.size == request.n_frames]
        from_neighbour.neighbour = ((_shares(request), (whole[0].tool_angle_deg, whole[0].depth_mm, whole[0].feed_mm_s))
                                    if whole else None)
    print("| start | strokes | s | frames planned | iterations |")
    print("|---|---|---|---|---|")
    for column, name in enumerate(("inverse net", f"neighbour (chains of {chain})")):
        print(f"| {name} | {len(requests)} | {seconds[column]:.2f} | {frames[column]} | {iterations[column]} |")
    print(f"neighbour / inverse net: {seconds[1] / seconds[0]:.2f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="*", default=[None], help="bundle folders (default: the shipped one)")
    parser.add_argument("--neighbour", type=int, metavar="CHAIN", help="compare starts from the neighbour's solution")
    args = parser.parse_args()
    requests = captured_requests()
    if args.neighbour:
        neighbour_starts(requests, load_bundle(args.models[0]), args.neighbour)
        return
    before = ((True, None), (False, None))
    now = None
    print(f"{len(requests)} strokes of the demo; first look {FIRST_LOOK_ITERATIONS} iterations")
    print("| bundle | solved before / now | IPOPT s before | now | now / before | objective within 1 % | "
          "now worse by > 1 % | now better by > 1 % |")
    print("|---|---|---|---|---|---|---|---|")
    for models in args.models:
        planner = LearnedPlanner(load_bundle(models))
        old = np.array([solved(planner, r, before) for r in requests], float)
        new = np.array([solved(planner, r, now) for r in requests], float)
        both = (old[:, 0] == 1) & (new[:, 0] == 1)
        change = (new[both, 2] - old[both, 2]) / np.maximum(np.abs(old[both, 2]), 1e-3)
        print(f"| {models or 'shipped'} | {int(old[:, 0].sum())} / {int(new[:, 0].sum())} | {old[:, 1].sum():.2f} | "
              f"{new[:, 1].sum():.2f} | {new[:, 1].sum() / old[:, 1].sum():.2f} | {int(np.sum(np.abs(change) <= 0.01))} "
              f"of {int(both.sum())} | {int(np.sum(change > 0.01))} | {int(np.sum(change < -0.01))} |")


if __name__ == "__main__":
    main()
