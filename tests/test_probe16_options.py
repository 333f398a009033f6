"""Probe 16 (issue 14): `carve plan --robot none` dropped `--board-origin-mm` and `--board-yaw-deg` without a
word."""

import pytest

from cli_refusal import refusal

PLAN = ["plan", "--target", "pattern:groove", "--pixel-mm", "4", "--planner", "boolean", "--robot", "none"]


@pytest.mark.parametrize("placing, named", [
    (["--board-origin-mm", "900", "-100", "50"], "--board-origin-mm places"),
    (["--board-yaw-deg", "45"], "--board-yaw-deg places"),
    (["--board-origin-mm", "900", "-100", "50", "--board-yaw-deg", "45"], "--board-origin-mm and --board-yaw-deg place"),
])
def test_a_board_placed_in_no_robots_cell_is_refused(placing, named, tmp_path, capsys):
    out = tmp_path / "p.json"
    message = refusal([*PLAN, *placing, "--out", out], capsys, quiet=False)
    assert f"carve plan: {named} the board in the robot's cell, but --robot none plans without one" in message
    assert not out.exists()
