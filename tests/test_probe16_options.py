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


def test_a_cut_dataset_is_saved_only_as_csv(tmp_path):
    from nets.dataset import save_dataset
    from nets.errors import DatasetError
    from nets.workshop import Workshop
    from nets.workshop.sessions import record_session

    data = record_session("human", Workshop(seed=0), n_cuts=1)
    for name in ("runs.json", "runs.txt", "runs"):
        with pytest.raises(DatasetError, match=r"a cut dataset is written as CSV \(contract 1\): give a file ending in"):
            save_dataset(data, tmp_path / name)
    assert list(tmp_path.iterdir()) == []
    assert save_dataset(data, tmp_path / "runs.CSV").exists()
