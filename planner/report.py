"""The report a person looks at: an HTML page with PNG figures, openable offline.

Target, predicted and workshop-carved surfaces side by side with their difference; the
commands and the predicted success along a few strokes; the bundle's success region over tool
angle and depth and its cross-validated confusion matrix (the paper's Fig. 7-9); the cycle time;
and the carved board as a GLB beside the page. Every workshop figure is labelled simulated.
"""

import html
import json
from pathlib import Path

import numpy as np

from robot_model.files import atomic_output
from targets.io import save_target

_STROKES_SHOWN = 6


def write_report(carving, evaluation, carved, bundle, out_dir, timing=None) -> dict:
    """Write ``report.html``, its figures and ``carved.glb`` into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"html": out / "report.html", "surfaces": out / "surfaces.png", "strokes": out / "strokes.png",
             "region": out / "success_region.png", "glb": out / "carved.glb"}
    _plot_surfaces(carving.target, carving.predicted, carved, paths["surfaces"])
    _plot_strokes(carving.plan, paths["strokes"])
    if bundle is not None:
        _plot_success_region(bundle, paths["region"])
    else:
        paths.pop("region")
    save_target(carved, paths["glb"])
    with atomic_output(paths["html"], encoding="utf-8") as file:
        file.write(_page(carving, evaluation, bundle, timing, paths))
    return paths


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path):
    plt = _pyplot()
    with atomic_output(path, "wb") as file:
        fig.savefig(file, format="png", dpi=100)
    plt.close(fig)


def _plot_surfaces(target, predicted, carved, path):
    plt = _pyplot()
    extent = (0, target.board.length_mm, 0, target.board.width_mm)
    deepest = max(target.max_depth_mm, carved.max_depth_mm, predicted.max_depth_mm, 1e-6)
    fig, axes = plt.subplots(1, 4, figsize=(18, 3.8), constrained_layout=True)
    panels = ((target.depth_mm, "target"), (predicted.depth_mm, "predicted by the planner"),
              (carved.depth_mm, "carved on the workshop (simulated)"))
    for ax, (depth, title) in zip(axes, panels):
        image = ax.imshow(depth, origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=deepest)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("x (mm)")
    fig.colorbar(image, ax=axes[:3], label="removal depth (mm)", shrink=0.8)
    difference = carved.depth_mm - target.depth_mm
    limit = max(np.abs(difference).max(), 1e-6)
    image = axes[3].imshow(difference, origin="lower", extent=extent, cmap="RdBu_r", vmin=-limit, vmax=limit)
    axes[3].set_title("carved - target (red: overcut)", fontsize=10)
    fig.colorbar(image, ax=axes[3], label="mm", shrink=0.8)
    axes[0].set_ylabel("y (mm)")
    _save(fig, path)


def _plot_strokes(plan, path):
    plt = _pyplot()
    cuts = sorted(plan.cuts, key=lambda c: -len(c.frames))[:_STROKES_SHOWN]
    rows = [("tool_angle_deg", "tool angle (deg)"), ("depth_mm", "commanded depth (mm)"), ("feed_mm_s", "feed (mm/s)")]
    if all("p_success" in f["predicted"] for c in cuts for f in c.frames):   # the baselines predict no success
        rows.append(("p_success", "predicted P(success)"))
    fig, axes = plt.subplots(len(rows), 1, figsize=(9, 2.25 * len(rows)), sharex=True)
    for cut in cuts:
        s = [f["s_mm"] for f in cut.frames]
        for ax, (key, label) in zip(axes, rows):
            values = [f["predicted"][key] if key == "p_success" else f[key] for f in cut.frames]
            ax.plot(s, values, marker=".", label=cut.id)
            ax.set_ylabel(label)
    axes[0].legend(fontsize=7, ncol=3)
    axes[-1].set_xlabel("s along the cut (mm)")
    fig.suptitle(f"The {plan.planner} plan's longest cut{'s' if len(cuts) > 1 else ''}, along each cut", fontsize=11)
    _save(fig, path)


def _plot_success_region(bundle, path):
    """The classifier's P(success) at mid-cut over tool angle and depth, for three grain angles."""
    plt = _pyplot()
    net = bundle["classifier"]
    angles, depths = np.linspace(15, 65, 101), np.linspace(0.5, 6.0, 56)
    angle, depth = np.meshgrid(angles, depths)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4), sharey=True)
    for ax, (grain, name) in zip(axes, ((0.0, "with"), (90.0, "across"), (180.0, "against"))):
        inputs = {"tool_angle_deg": angle.ravel(), "grain_angle_deg": np.full(angle.size, grain),
                  "feed_mm_s": np.full(angle.size, 20.0), "target_depth_mm": depth.ravel(),
                  "target_length_mm": np.full(angle.size, 100.0), "s_mm": np.full(angle.size, 50.0)}
        logit = net.predict(np.column_stack([inputs[c] for c in net.inputs]))[:, net.outputs.index("success")]
        p = (1.0 / (1.0 + np.exp(-logit))).reshape(angle.shape)
        image = ax.imshow(p, origin="lower", extent=(angles[0], angles[-1], depths[0], depths[-1]), aspect="auto",
                          cmap="RdYlGn", vmin=0, vmax=1)
        ax.contour(angles, depths, p, levels=[0.5], colors="k", linewidths=1)
        ax.set_title(f"{name} the grain", fontsize=10)
        ax.set_xlabel("tool angle (deg)")
    axes[0].set_ylabel("commanded depth (mm)")
    fig.colorbar(image, ax=axes, label="P(success), feed 20 mm/s, 100 mm cut, mid-cut")
    fig.suptitle("Success region of the bundle's classifier (trained on simulated sessions)", fontsize=11)
    _save(fig, path)


def _region_rows(s, belief) -> list:
    """The figures over the target region, and the plan's belief against the target and the carving."""
    band = s["band_mm"]
    rows = [("target region", f"{s['region_area_mm2'] / 100:.1f} cm² (deeper than {s['region_tolerance_mm']:g} mm)"),
            ("region RMSE / MAE", f"{s['region_rmse_mm']:.3f} / {s['region_mae_mm']:.3f} mm"),
            (f"region within ±{band:g} mm of the target", f"{100 * s['region_within_fraction']:.1f} %"),
            (f"region short / over by more than {band:g} mm",
             f"{100 * s['region_short_fraction']:.1f} / {100 * s['region_over_fraction']:.1f} %"),
            ("region largest overcut", f"{s['region_max_overcut_mm']:.2f} mm"),
            ("coverage", f"{100 * s['coverage']:.1f} %")]
    if belief is None:
        return rows + [("plan's belief", "none: the plan's frames hold no predictions")]
    return rows + [("belief region RMSE (planning error: predicted against target)",
                    f"{belief['region_rmse_mm']:.3f} mm"),
                   ("belief vs carved region RMSE (model error: predicted against carved)",
                    f"{belief['belief_vs_carved_region_rmse_mm']:.3f} mm")]


def _page(carving, evaluation, bundle, timing, paths) -> str:
    e = evaluation.to_dict()
    s = e["surface"]
    plan = carving.plan
    rows = [("planner", plan.planner), ("cuts / passes / frames", f"{len(plan.cuts)} / {len(plan.passes())} / {plan.n_frames}"),
            *_region_rows(s, e["belief"]),
            ("surface RMSE / MAE (whole board)", f"{s['rmse_mm']:.3f} / {s['mae_mm']:.3f} mm"),
            ("largest overcut / undercut", f"{s['max_overcut_mm']:.2f} / {s['max_undercut_mm']:.2f} mm"),
            ("removed / target volume", f"{s['removed_volume_mm3'] / 1000:.1f} / {s['target_volume_mm3'] / 1000:.1f} cm³"),
            ("tool-damaging / no-removal frames", f"{e['tool_damaging_frames']} / {e['no_removal_frames']}"),
            ("cutting time", f"{e['cutting_time_s']:.1f} s"),
            ("removal per minute", f"{e['removal_per_minute_mm3'] / 1000:.1f} cm³/min")]
    if timing is not None:
        rows += [(f"robot time: {key.replace('_', ' ')}", f"{value:.1f} s") for key, value in timing.items()]
    table = "\n".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
    notes = "".join(f"<li>{html.escape(n['stroke'])}: {html.escape(n['reason'])}</li>" for n in plan.notes[:40])
    confusion = ""
    if bundle is not None:
        c = bundle.cv_details.get("classifier", {}).get("success_confusion")
        if c:
            confusion = ("<h2>Cross-validated success confusion of the bundle's classifier</h2>"
                         "<table><tr><th>true \\ predicted</th><th>not successful</th><th>successful</th></tr>"
                         f"<tr><th>not successful</th><td>{c[0][0]:.2f}</td><td>{c[0][1]:.2f}</td></tr>"
                         f"<tr><th>successful</th><td>{c[1][0]:.2f}</td><td>{c[1][1]:.2f}</td></tr></table>")
    region = f'<h2>Success region</h2><img src="{paths["region"].name}" alt="success region">' if "region" in paths else ""
    board = html.escape(json.dumps(plan.board))
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>adaptive-carving report</title>
<style>body{{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em}}img{{max-width:100%}}
table{{border-collapse:collapse}}th,td{{border:1px solid #ccc;padding:4px 8px;text-align:left}}</style></head>
<body>
<h1>adaptive-carving: {html.escape(plan.planner)} plan</h1>
<p id="simulated"><strong>Simulated.</strong> The carved surface and every figure about it come from the virtual
workshop, a model of lime and a 20 mm sweep-9 gouge, not from real timber. Board: {board}.</p>
<h2>Summary</h2><table id="summary">{table}</table>
<p>The region figures are taken over the target region alone, where the target is deeper than
{s["region_tolerance_mm"]:g} mm; the whole-board figures also count the untouched wood around it. The plan's belief
is the surface its own predictions say it carves.</p>
<h2>Surfaces</h2><img src="{paths["surfaces"].name}" alt="target, predicted and carved surfaces">
<p>3-D view: <a href="{paths["glb"].name}">carved.glb</a> (the carved board as a solid; opens in a glTF viewer or Blender).</p>
<h2>Along the cuts</h2><img src="{paths["strokes"].name}" alt="tool angle, depth, feed and success along cuts">
{region}
{confusion}
<h2>Strokes not planned as laid out</h2><ul>{notes or "<li>none</li>"}</ul>
</body></html>
"""
