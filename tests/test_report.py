"""The report's summary table, read from its HTML (test_report_browser.py renders it in Chromium)."""

import pytest

from planner.api import plan_target
from planner.report import write_report
from targets.board import Board


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    carving = plan_target("pattern:flutes", pixel_mm=2.0, planner="boolean", board=Board(120.0, 60.0), workers=1,
                          robot=None)
    evaluation, carved = carving.carve_on_workshop()
    html = write_report(carving, evaluation, carved, None, tmp_path_factory.mktemp("report"))["html"]
    return evaluation, html.read_text(encoding="utf-8")


def test_the_summary_shows_the_region_figures_and_the_belief(page):
    evaluation, text = page
    s, belief = evaluation.surface, evaluation.belief
    for label, shown in (("region RMSE / MAE", f"{s['region_rmse_mm']:.3f} / {s['region_mae_mm']:.3f} mm"),
                         ("region within ±0.5 mm of the target", f"{100 * s['region_within_fraction']:.1f} %"),
                         ("region short / over by more than 0.5 mm",
                          f"{100 * s['region_short_fraction']:.1f} / {100 * s['region_over_fraction']:.1f} %"),
                         ("coverage", f"{100 * s['coverage']:.1f} %"),
                         ("belief region RMSE", f"{belief['region_rmse_mm']:.3f} mm"),
                         ("belief vs carved region RMSE", f"{belief['belief_vs_carved_region_rmse_mm']:.3f} mm"),
                         ("surface RMSE / MAE (whole board)", f"{s['rmse_mm']:.3f} / {s['mae_mm']:.3f} mm")):
        assert label in text and f"<td>{shown}</td>" in text, label
    assert "Simulated." in text
