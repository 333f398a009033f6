"""Reconstruction (the paper's third mode): grooves found in carved heightfields, commands
recovered with the inverse net, and the plan written for the robot.

Tolerances, and why:

- a groove's end is resolved to a pixel (a pixel is carved when its centre lies in the groove),
  so ends are checked to one pixel, ``PIXEL_MM``;
- a centre line is a one-pixel line smoothed along its length: its heading at an end, taken
  over 4 mm of a line whose pixel steps wander a quarter pixel, is good to ``END_HEADING_DEG``;
  over the whole groove (end to end) to ``CHORD_HEADING_DEG``;
- depths are measured on the heightfield smoothed by 0.5 mm, which raises a gouge arc's bottom
  by about sigma^2 / 2R = 0.0125 mm: ``DEPTH_MM``; widths come from where the profile crosses
  half depth, read to a quarter pixel either side: ``WIDTH_MM``.

The round trip against the commanded cuts uses the inverse net's own cross-validation from the
bundle's manifest (see :func:`cv_bound`).
"""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from planner.api import load_bundle
from planner.cli import main
from planner.errors import PlannerError
from planner.plan import Plan
from planner.reconstruct import detect_grooves, reconstruct
from planner.reconstruct.profile import measure_frames
from planner.reconstruct.round_trip import DatasetDraw, DomainDraw, carve_on_workshop, compare, random_cuts
from robot_model.gouge import DEFAULT_GOUGE
from targets.board import Board
from targets.carving import Stroke, carve
from targets.heightfield import Heightfield

PIXEL_MM = 0.5
END_HEADING_DEG = 2.0
CHORD_HEADING_DEG = 0.5
DEPTH_MM = 0.02
WIDTH_MM = 0.25


@pytest.fixture(scope="module")
def bundle():
    return load_bundle()


def board(grain_direction_deg=0.0, length_mm=300.0, width_mm=200.0):
    return Heightfield.flat(Board(length_mm, width_mm, grain_direction_deg=grain_direction_deg), PIXEL_MM)


def straight(start, heading_deg, length_mm, depth_mm):
    h = np.deg2rad(heading_deg)
    t = np.array([0.0, length_mm])
    depth = np.full(2, depth_mm)
    return Stroke.of_gouge(start[0] + t * np.cos(h), start[1] + t * np.sin(h), depth, DEFAULT_GOUGE)


def ends(groove):
    return np.array([[groove.x_mm[0], groove.y_mm[0]], [groove.x_mm[-1], groove.y_mm[-1]]])


def assert_ends(groove, expected, tolerance_mm=PIXEL_MM):
    """The groove's two ends match the expected two, in either order."""
    found = ends(groove)
    expected = np.asarray(expected, float)
    error = min(np.abs(found - expected).max(), np.abs(found[::-1] - expected).max())
    assert error <= tolerance_mm, f"ends {found.round(2).tolist()} against {expected.tolist()}"


def chord_heading(groove):
    (x0, y0), (x1, y1) = ends(groove)
    return math.degrees(math.atan2(y1 - y0, x1 - x0)) % 360.0


def heading_error(a, b, undirected=True):
    turn = abs((a - b + 180.0) % 360.0 - 180.0)
    return min(turn, 180.0 - turn) if undirected else turn


@pytest.mark.parametrize("heading_deg", [0.0, 30.0, 90.0, 143.0])
def test_a_straight_groove_is_found_end_to_end_with_its_section(heading_deg):
    carved = carve(board(), [straight((150.0, 60.0), heading_deg, 100.0, 2.0)])
    found = detect_grooves(carved).grooves
    assert len(found) == 1
    h = np.deg2rad(heading_deg)
    assert_ends(found[0], [[150.0, 60.0], [150.0 + 100.0 * np.cos(h), 60.0 + 100.0 * np.sin(h)]])
    assert heading_error(chord_heading(found[0]), heading_deg) <= CHORD_HEADING_DEG
    for s, local in zip((1.0, found[0].length_mm - 1.0), found[0].at([1.0, found[0].length_mm - 1.0])[2]):
        assert heading_error(local, heading_deg) <= END_HEADING_DEG, f"heading at s = {s:.1f} mm"
    middle = measure_frames(found[0], carved, [50.0], reach_mm=20.0)
    assert abs(middle.depth_mm[0] - 2.0) <= DEPTH_MM
    assert abs(middle.width_mm[0] - DEFAULT_GOUGE.width_at_depth(2.0)) <= WIDTH_MM


def test_a_curved_groove_is_traced_round_its_bend():
    # Straight lead-in and lead-out, so that the ends are square (a bend's round join would reach past them).
    t = np.linspace(0.0, np.pi / 2, 40)
    x = np.r_[85.0, 100.0 + 60.0 * np.sin(t), 160.0]
    y = np.r_[40.0, 40.0 + 60.0 * (1.0 - np.cos(t)), 115.0]
    carved = carve(board(), [Stroke.of_gouge(x, y, np.full(x.shape, 1.5), DEFAULT_GOUGE)])
    found = detect_grooves(carved).grooves
    assert len(found) == 1
    groove = found[0]
    assert_ends(groove, [[85.0, 40.0], [160.0, 115.0]])
    assert abs(groove.length_mm - np.hypot(np.diff(x), np.diff(y)).sum()) <= 2 * PIXEL_MM
    start, stop = groove.at([1.0, groove.length_mm - 1.0])[2]
    assert {round(heading_error(start, 0.0)), round(heading_error(stop, 0.0))} == {0, 90}
    # Along the bend the centre line stays on the arc.
    x_mid, y_mid, _ = groove.at(np.linspace(20.0, groove.length_mm - 20.0, 30))
    radius = np.hypot(x_mid - 100.0, y_mid - 100.0)
    assert np.abs(radius[(x_mid > 101.0) & (y_mid < 99.0)] - 60.0).max() <= PIXEL_MM


def test_several_grooves_on_one_board_are_each_found_once():
    layout = [((30.0, 30.0), 0.0, 120.0, 2.5), ((200.0, 20.0), 90.0, 150.0, 1.0),
              ((40.0, 170.0), -20.0, 90.0, 1.8), ((150.0, 90.0), 135.0, 60.0, 3.0)]
    carved = carve(board(), [straight(*cut) for cut in layout])
    found = detect_grooves(carved).grooves
    assert len(found) == len(layout)
    for start, heading, length, _ in layout:
        h = np.deg2rad(heading)
        expected = np.array([start, (start[0] + length * np.cos(h), start[1] + length * np.sin(h))])
        match = min(found, key=lambda g: np.abs(np.sort(ends(g), axis=0) - np.sort(expected, axis=0)).max())
        assert_ends(match, expected)
        assert heading_error(chord_heading(match), heading) <= CHORD_HEADING_DEG


def test_grooves_that_cross_are_split_and_reported(bundle):
    carved = carve(board(), [straight((40.0, 100.0), 0.0, 180.0, 2.0), straight((130.0, 20.0), 90.0, 160.0, 1.5)])
    found = reconstruct(carved, bundle)
    assert len(found.plan.cuts) == 2
    assert sorted(round(c.groove.length_mm) for c in found.cuts) == [160, 180]
    for cut in found.cuts:
        assert heading_error(chord_heading(cut.groove), 0.0) <= CHORD_HEADING_DEG or \
            heading_error(chord_heading(cut.groove), 90.0) <= CHORD_HEADING_DEG
    reported = [n["reason"] for n in found.plan.notes if n["action"] == "reported"]
    assert sum("crosses or meets" in r for r in reported) == 2
    assert any("interpolated" in r for r in reported), "the frames inside the crossing are not measurable"


def test_grooves_that_overlap_side_by_side_are_split_and_reported(bundle):
    # 12 mm wide each, 9 mm apart: they cut into each other but a ridge still parts their valleys.
    carved = carve(board(), [straight((40.0, 100.0), 0.0, 150.0, 2.0), straight((40.0, 109.0), 0.0, 150.0, 2.0)])
    found = reconstruct(carved, bundle)
    assert len(found.plan.cuts) == 2
    rows = sorted(float(np.mean(c.groove.y_mm)) for c in found.cuts)
    assert abs(rows[0] - 100.0) <= PIXEL_MM and abs(rows[1] - 109.0) <= PIXEL_MM
    reported = [n["reason"] for n in found.plan.notes if n["action"] == "reported"]
    assert sum("side by side" in r for r in reported) == 2


def test_cuts_end_to_end_with_uncarved_wood_between_stay_apart():
    carved = carve(board(), [straight((20.0, 100.0), 0.0, 120.0, 2.0), straight((150.0, 100.0), 0.0, 120.0, 2.0)])
    found = detect_grooves(carved).grooves
    assert len(found) == 2
    assert_ends(found[0], [[20.0, 100.0], [140.0, 100.0]]) if found[0].x_mm.min() < 100 else \
        assert_ends(found[0], [[150.0, 100.0], [270.0, 100.0]])


def test_the_entry_is_the_end_the_gouge_ramped_in_at():
    # Depth rises over the first 6 mm and the cut ends at full depth: it ran towards -x,
    # even on a board whose grain says cutting towards +x would be with the grain.
    x = np.array([200.0, 194.0, 60.0])
    depth = np.array([0.25, 2.0, 2.0])
    carved = carve(board(grain_direction_deg=0.0), [Stroke.of_gouge(x, np.full(3, 100.0), depth, DEFAULT_GOUGE)])
    groove = detect_grooves(carved).grooves[0]
    assert groove.direction == "entry ramp"
    assert groove.x_mm[0] > groove.x_mm[-1]
    assert heading_error(groove.at([70.0])[2][0], 180.0, undirected=False) <= END_HEADING_DEG


@pytest.mark.parametrize("grain_direction_deg, expected_heading_deg", [(0.0, 0.0), (180.0, 180.0), (100.0, 180.0)])
def test_a_groove_whose_ends_look_alike_is_taken_to_run_with_the_grain(grain_direction_deg, expected_heading_deg):
    carved = carve(board(grain_direction_deg), [straight((60.0, 100.0), 0.0, 150.0, 2.0)])
    groove = detect_grooves(carved).grooves[0]
    assert groove.direction == "with the grain"
    assert heading_error(chord_heading(groove), expected_heading_deg, undirected=False) <= CHORD_HEADING_DEG


def test_a_dent_is_set_aside_and_a_flat_board_is_refused(bundle):
    groove, dent = straight((40.0, 60.0), 0.0, 150.0, 2.0), straight((100.0, 150.0), 0.0, 9.0, 1.0)
    found = reconstruct(carve(board(), [groove, dent]), bundle)
    assert len(found.plan.cuts) == 1
    assert [n["reason"] for n in found.plan.notes if n["action"] == "set aside"] == [
        "a carved feature near x 104.2 mm, y 149.8 mm is 9.3 mm long; a groove must be at least 10 mm"]
    with pytest.raises(PlannerError, match=r"no grooves found to reconstruct: a carved feature near .* is 9.3 mm long"):
        reconstruct(carve(board(), [dent]), bundle)
    with pytest.raises(PlannerError, match=r"no grooves found .*\(the deepest point is 0\.00 mm\)"):
        reconstruct(board(), bundle)


def test_a_groove_off_the_board_s_edge_is_reported_as_a_lower_bound(bundle):
    found = reconstruct(carve(board(), [straight((-10.0, 100.0), 0.0, 120.0, 2.0)]), bundle)
    assert len(found.plan.cuts) == 1
    assert abs(found.cuts[0].carved_length_mm - 110.0) <= PIXEL_MM
    assert [n["reason"] for n in found.plan.notes] == [
        "the groove runs off the board's edge: its carved length, and so its commanded length, is a lower bound"]


def test_a_bundle_without_an_inverse_net_is_refused(bundle):
    forward_only = replace(bundle, nets={k: v for k, v in bundle.nets.items() if k != "inverse"})
    carved = carve(board(), [straight((40.0, 100.0), 0.0, 120.0, 2.0)])
    with pytest.raises(PlannerError, match="the model bundle has no inverse net"):
        reconstruct(carved, forward_only)


def test_a_groove_longer_than_any_trained_cut_is_split_into_cuts_end_to_end(bundle):
    longest = dict(zip(bundle.domain.columns, bundle.domain.high))["target_length_mm"]
    carved = carve(board(), [straight((20.0, 100.0), 0.0, 260.0, 2.0)])
    found = reconstruct(carved, bundle)
    assert len(found.plan.cuts) == math.ceil(260.4 / longest)
    assert all(c.frames[-1]["target_length_mm"] <= longest for c in found.plan.cuts)
    starts = [c.frames[0]["x_mm"] for c in found.plan.cuts]
    assert starts == sorted(starts), "the parts are cut one after the other"
    # split, and where the inverse net proposed commands outside the nets' box, clipped and reported
    assert "split" in {n["action"] for n in found.plan.notes}
    assert all(n["action"] == "split" or "clipped to the nets' domain box" in n["reason"] for n in found.plan.notes)


@pytest.fixture(scope="module")
def workshop_board(bundle):
    """Three cuts drawn in the bundle's domain, carved on the workshop (simulated).

    Drawn no shallower than 0.5 mm: the domain also holds the carver's finishing cuts (from
    0.26 mm), whose ends a scan with 0.1 mm of noise cannot place (one such cut's length came out
    32 mm short in the noisy-scan test below)."""
    columns = list(bundle.domain.columns)
    low = np.array(bundle.domain.low, float)
    low[columns.index("target_depth_mm")] = max(low[columns.index("target_depth_mm")], 0.5)
    resolvable = replace(bundle, domain=replace(bundle.domain, low=low))
    carved = carve_on_workshop(random_cuts(DomainDraw(resolvable), 3, seed=2), seed=2)
    assert len(carved.commanded.cuts) >= 2
    return carved, reconstruct(carved.heightfield, bundle)


def matched(commanded, found):
    errors, missed, spurious = compare(commanded, found.plan)
    assert not missed and spurious == 0
    by_id = {}
    for cut in commanded.cuts:
        middle = np.mean([[f["x_mm"], f["y_mm"]] for f in cut.frames], axis=0)
        by_id[cut.id] = min(found.cuts, key=lambda c: np.hypot(*(np.mean([c.frames.x_mm, c.frames.y_mm], axis=1)
                                                                  - middle)))
    return by_id


def test_workshop_grooves_are_measured_as_the_workshop_carved_them(workshop_board):
    """Depth, width and carved length, frame by frame, against the workshop's own outcomes, and
    each cut found running the way it was cut."""
    carved, found = workshop_board
    errors, _, _ = compare(carved.commanded, found.plan)
    assert not any(e.reversed for e in errors)
    assert all(c.groove.direction == "entry ramp" for c in found.cuts)
    by_id = matched(carved.commanded, found)
    for cut, truth in zip(carved.commanded.cuts, carved.outcomes):
        recovered = by_id[cut.id]
        assert abs(recovered.carved_length_mm - truth["length_mm"]) <= 2 * PIXEL_MM
        s = np.array([f["s_mm"] for f in cut.frames])
        heading = np.deg2rad(cut.frames[0]["heading_deg"])
        origin = np.array([cut.frames[0]["x_mm"], cut.frames[0]["y_mm"]]) - s[0] * np.array([np.cos(heading),
                                                                                               np.sin(heading)])
        along = ((recovered.frames.x_mm - origin[0]) * np.cos(heading)
                 + (recovered.frames.y_mm - origin[1]) * np.sin(heading))
        inside = (along > s[0]) & (along < s[-1])
        depth = np.interp(along[inside], s, truth["depth_mm"])
        width = np.interp(along[inside], s, truth["width_mm"])
        # Between frames the workshop's depth and width are taken as linear, as targets.carving sweeps them.
        assert np.abs(recovered.frames.depth_mm[inside] - depth).max() <= 5 * DEPTH_MM
        assert np.abs(recovered.frames.width_mm[inside] - width).max() <= 2 * PIXEL_MM


def test_a_noisy_scan_of_the_board_gives_the_same_cuts(bundle, workshop_board):
    """A scan's noise, 0.1 mm per pixel, finds the same cuts. Their carved lengths stay within
    three pixels of the workshop's (the noise moves where the entry ramp, rising at least
    0.2 mm per mm, passes the removal depth, by about half a millimetre, and a pixel either
    way), and depths typically within 0.05 mm (the 0.5 mm smoothing averages about 12 pixels)."""
    carved, _ = workshop_board
    rng = np.random.default_rng(7)
    depth = carved.heightfield.depth_mm
    scan = carved.heightfield.with_depth(np.clip(depth + rng.normal(0.0, 0.1, depth.shape), 0.0, None))
    found = reconstruct(scan, bundle)
    by_id = matched(carved.commanded, found)
    clean = matched(carved.commanded, workshop_board[1])
    for cut, truth in zip(carved.commanded.cuts, carved.outcomes):
        assert abs(by_id[cut.id].carved_length_mm - truth["length_mm"]) <= 3 * PIXEL_MM
        assert np.median(np.abs(by_id[cut.id].frames.depth_mm - clean[cut.id].frames.depth_mm)) <= 0.05


def test_the_inverse_net_answers_from_the_heightfield_as_from_the_workshop_truth(bundle, workshop_board):
    """Measuring the groove costs the net at most half its own cross-validated error."""
    carved, found = workshop_board
    inverse = bundle["inverse"]
    cv = bundle.cv["inverse"]
    by_id = matched(carved.commanded, found)
    for cut, truth in zip(carved.commanded.cuts, carved.outcomes):
        n = len(cut.frames)
        exact = {"depth_mm": truth["depth_mm"], "width_mm": truth["width_mm"],
                 "length_mm": np.full(n, truth["length_mm"]),
                 "grain_angle_deg": np.full(n, cut.frames[0]["grain_angle_deg"]),
                 "s_mm": np.array([f["s_mm"] for f in cut.frames])}
        answer = inverse.predict(np.column_stack([exact[name] for name in inverse.inputs]))
        recovered = by_id[cut.id].per_frame
        assert abs(recovered["tool_angle_deg"].mean() - answer[:, 0].mean()) <= 0.5 * cv["tool_angle_deg"]["mae"]
        assert abs(np.median(recovered["target_length_mm"]) - np.median(answer[:, 1])) <= \
            0.5 * cv["target_length_mm"]["mae"]


def cv_bound(cv: dict, n_cuts: int) -> float:
    """The largest MAE over ``n_cuts`` cuts that the cross-validation allows.

    The CV MAE, plus two fold SDs (the spread of the MAE from fold to fold), plus three standard
    errors of a mean of ``n_cuts`` absolute errors whose mean is the CV MAE: an absolute
    error's SD is at most that of a half-normal's, sqrt(pi/2 - 1) ~ 0.76 times its mean.
    """
    return cv["mae"] + 2.0 * cv["sd"] + 3.0 * math.sqrt(math.pi / 2.0 - 1.0) * cv["mae"] / math.sqrt(n_cuts)


@pytest.mark.slow
def test_cuts_like_the_training_data_round_trip_within_the_cross_validation(bundle):
    """Seeded workshop cuts of the kind the inverse net was cross-validated on: the clean cuts of
    the training sessions recorded again with another seed (so the net never saw them), carved
    at new places on new boards."""
    from nets.default_bundle import default_training_data
    from nets.features import INVERSE

    draws = DatasetDraw(INVERSE.select(default_training_data(seed=1)))
    errors = []
    for seed in (11, 12, 13):
        carved = carve_on_workshop(random_cuts(draws, 4, seed, board=Board(400.0, 300.0)), seed=seed)
        found = reconstruct(carved.heightfield, bundle)
        cut_errors, missed, spurious = compare(carved.commanded, found.plan)
        assert not missed and spurious == 0, (seed, missed, spurious)
        errors += cut_errors
    assert len(errors) >= 8
    cv = bundle.cv["inverse"]
    angle = np.mean([e.tool_angle_deg for e in errors])
    length = np.mean([abs(e.target_length_mm) for e in errors])
    assert angle <= cv_bound(cv["tool_angle_deg"], len(errors)), angle
    assert length <= cv_bound(cv["target_length_mm"], len(errors)), length


def test_reconstruct_refuses_a_flat_board_in_one_line(tmp_path, capsys):
    source = tmp_path / "flat.npy"
    np.save(source, np.zeros((100, 200)))
    out = tmp_path / "plan.json"
    assert main(["reconstruct", str(source), "--pixel-mm", "0.5", "--out", str(out)]) != 0
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and error[0].startswith("carve reconstruct: no grooves found to reconstruct")
    assert not out.exists()


@pytest.mark.slow
def test_the_written_plan_loads_and_carve_rapid_accepts_it(tmp_path, capsys):
    """A designed target (the paper's alternative: a geometry from a Boolean subtraction) back to
    a program for the robot."""
    out = tmp_path / "plan.json"
    assert main(["reconstruct", "pattern:flutes", "--out", str(out)]) == 0
    assert f"wrote {out}: 12 cuts reconstructed from 6 grooves" in capsys.readouterr().out
    plan = Plan.load(out)
    assert plan.planner == "reconstructed" and len(plan.cuts) == 12
    frame = json.loads(out.read_text())["cuts"][0]["frames"][0]
    assert frame["measured"]["length_mm"] > 0 and 0 <= frame["predicted"]["p_success"] <= 1
    assert main(["rapid", str(out), "--out", str(tmp_path / "flutes.mod")]) == 0, capsys.readouterr().err
    assert (tmp_path / "flutes.mod").is_file()


def test_a_scan_mesh_in_the_board_frame_reconstructs_like_its_heightfield(tmp_path, bundle):
    from targets.io import load_target, save_target

    carved = carve(board(length_mm=150.0, width_mm=100.0), [straight((20.0, 30.0), 0.0, 110.0, 2.0),
                                                            straight((30.0, 80.0), -10.0, 90.0, 1.2)])
    mesh = save_target(carved, tmp_path / "scan.stl")
    scanned = load_target(mesh, pixel_mm=PIXEL_MM)
    from_mesh, from_grid = reconstruct(scanned, bundle), reconstruct(carved, bundle)
    assert len(from_mesh.plan.cuts) == len(from_grid.plan.cuts) == 2
    for a, b in zip(from_mesh.cuts, from_grid.cuts):
        assert abs(a.carved_length_mm - b.carved_length_mm) <= PIXEL_MM
        assert abs(a.target_length_mm - b.target_length_mm) <= 1.0
