"""``carve batch``: a folder planned on a local pool and on a Dask cluster, resumed, a worker killed."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from planner.batch import BatchSettings, plan_one, run_batch
from planner.cli import main
from planner.errors import PlannerError
from robot_model.files import file_sha256
from targets.board import Board
from targets.heightfield import Heightfield
from targets.io import save_target

BOOLEAN = BatchSettings("boolean", pixel_mm=1.0)
GOOD = {"board-a.npy", "board-b.npy", "relief.png", "pattern_flutes"}


def groove(rows, columns, depth_mm):
    """A 60 x 40 mm board at 1 mm with one rectangular groove."""
    depth = np.zeros((40, 60))
    depth[rows, columns] = depth_mm
    return depth


def crash_on_board_a(source, settings):
    """Stands for a worker killed mid-run (out of memory, a crash in a solver) on one target."""
    if Path(source).name == "board-a.npy":
        os._exit(3)
    return plan_one(source, settings)


def statuses(rows):
    return {r.name: r.status for r in rows}


@pytest.fixture()
def folder(tmp_path):
    targets = tmp_path / "targets"
    targets.mkdir()
    np.save(targets / "board-a.npy", groove(slice(15, 25), slice(5, 55), 2.0))
    np.save(targets / "board-b.npy", groove(slice(10, 30), slice(10, 20), 1.5))
    save_target(Heightfield(groove(slice(5, 15), slice(20, 50), 1.0), 1.0, Board(60.0, 40.0)), targets / "relief.png")
    (targets / "broken.png").write_text("this is not an image")
    (targets / "patterns.txt").write_text("# a built-in pattern\npattern:flutes\n")
    return targets


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of 2 worker processes; its tests come last, so that no local pool forks its threads."""
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("dask.distributed")
    import cloudpickle

    # The workers are fresh processes that cannot import this test module: send its functions whole.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    # No retries by the scheduler, so that a worker's death reaches the batch at once (a production
    # cluster's default retries it three times first).
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        local = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with local:
        yield local.scheduler_address
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def test_command_plans_the_folder_records_the_broken_file_and_resumes(folder, tmp_path):
    out = tmp_path / "out"
    command = [sys.executable, "-m", "planner.cli", "batch", folder, "--out", out, "--planner", "boolean",
               "--pixel-mm", "1", "--workers", "2"]
    done = subprocess.run(list(map(str, command)), capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    assert done.stderr.strip().splitlines()[-1].startswith("carve batch: 1 of 5 targets failed")
    assert all(name in done.stdout for name in GOOD | {"broken.png", "RMSE (mm)", "damaging frames", "region RMSE (mm)",
                                                       "coverage (%)"})
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"] == {"done": 4, "skipped": 0, "failed": 1}
    listed = {row["name"]: row["status"] for row in summary["targets"]}
    assert listed == {**dict.fromkeys(GOOD, "done"), "broken.png": "failed"}
    failed = json.loads((out / "broken.png" / "failed.json").read_text())
    assert "as a PNG image" in failed["reason"] and failed["retryable"] is False
    record = json.loads((out / "board-a.npy" / "done.json").read_text())
    assert record["input_sha256"] == file_sha256(folder / "board-a.npy") and record["cuts"] > 0
    assert json.loads((out / "board-a.npy" / "evaluation.json").read_text())["simulated"] is True

    rerun = subprocess.run(list(map(str, command)), capture_output=True, text=True, timeout=120)
    summary = json.loads((out / "summary.json").read_text())
    assert rerun.returncode == 1 and summary["counts"] == {"done": 0, "skipped": 4, "failed": 1}
    skipped = [row for row in summary["targets"] if row["status"] == "skipped"]
    assert all(row["region_rmse_mm"] >= 0 and 0 <= row["coverage"] <= 1 for row in skipped)   # kept in done.json

    np.save(folder / "board-b.npy", groove(slice(10, 30), slice(30, 40), 1.5))
    rows = run_batch(folder, out, BOOLEAN, workers=2)
    assert statuses(rows) == {**dict.fromkeys(GOOD, "skipped"), "board-b.npy": "done", "broken.png": "failed"}
    record = json.loads((out / "board-b.npy" / "done.json").read_text())
    assert record["input_sha256"] == file_sha256(folder / "board-b.npy")


def test_learned_planner_on_a_tiny_target(tmp_path):
    folder = tmp_path / "targets"
    folder.mkdir()
    np.save(folder / "tiny.npy", groove(slice(15, 25), slice(5, 55), 2.0))
    [row] = run_batch(folder, tmp_path / "out", BatchSettings("learned", pixel_mm=1.0), workers=1)
    assert (row.status, row.reason) == ("done", None) and row.cuts > 0 and row.rmse_mm < 1.0
    # A round gouge cannot cut this groove's vertical walls without cutting beside it, so the
    # board's RMSE need not be the smaller; both are reported, each over its own pixels.
    assert 0 < row.region_rmse_mm < 1.0 and 0 < row.coverage <= 1
    assert json.loads((tmp_path / "out" / "tiny.npy" / "plan.json").read_text())["planner"] == "learned"


def test_a_killed_worker_fails_its_target_only_and_a_rerun_redoes_it(folder, tmp_path):
    rows = run_batch(folder, tmp_path / "out", BOOLEAN, workers=2, plan=crash_on_board_a)
    assert statuses(rows) == {**dict.fromkeys(GOOD - {"board-a.npy"}, "done"), "board-a.npy": "failed",
                              "broken.png": "failed"}
    assert {r.name: r.retryable for r in rows if r.status == "failed"} == {"board-a.npy": True, "broken.png": False}
    assert json.loads((tmp_path / "out" / "board-a.npy" / "failed.json").read_text())["retryable"] is True
    rows = run_batch(folder, tmp_path / "out", BOOLEAN, workers=2)
    assert statuses(rows)["board-a.npy"] == "done" and not (tmp_path / "out" / "board-a.npy" / "failed.json").exists()


def test_output_names_stay_inside_out(tmp_path):
    folder = tmp_path / "targets"
    folder.mkdir()
    np.save(folder / "a b.npy", groove(slice(15, 25), slice(5, 55), 2.0))
    np.save(folder / "a_b.npy", groove(slice(15, 25), slice(5, 55), 1.0))
    (folder / "patterns.txt").write_text("pattern:../../escape\n")
    rows = run_batch(folder, tmp_path / "out", BOOLEAN, workers=1)
    assert [r.name for r in rows] == ["a_b.npy", "a_b.npy-2", "pattern_.._.._escape"]
    assert rows[2].status == "failed" and "unknown" in rows[2].reason
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "targets"]
    assert all((tmp_path / "out" / r.name).parent == tmp_path / "out" for r in rows)


def test_a_bad_patterns_line_is_refused_with_its_number(tmp_path):
    (tmp_path / "patterns.txt").write_text("pattern:flutes\n\n/etc/passwd\n")
    with pytest.raises(PlannerError, match=r"line 3 of .*patterns.txt is '/etc/passwd'; each line must be pattern:"):
        run_batch(tmp_path, tmp_path / "out", BOOLEAN, workers=1)


def test_scheduler_without_dask_names_the_extra(folder, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    assert main(["batch", str(folder), "--out", str(tmp_path / "out"), "--planner", "boolean",
                 "--scheduler", "tcp://127.0.0.1:1"]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "pip install 'adaptive-carving[batch]'" in lines[0]
    assert not (tmp_path / "out").exists()   # the third probe: a batch that cannot start leaves no folder


@pytest.mark.slow
def test_dask_cluster_plans_as_the_local_pool(folder, tmp_path, cluster):
    rows = run_batch(folder, tmp_path / "dask", BOOLEAN, scheduler=cluster)
    assert statuses(rows) == {**dict.fromkeys(GOOD, "done"), "broken.png": "failed"}
    # What a local pool's worker plans, planned here: a pool would fork this process's cluster threads.
    for name, source in (("board-a.npy", str(folder / "board-a.npy")), ("pattern_flutes", "pattern:flutes")):
        local = json.loads(json.dumps(plan_one(source, BOOLEAN)["plan"]))
        assert json.loads((tmp_path / "dask" / name / "plan.json").read_text()) == local


@pytest.mark.slow
def test_a_killed_dask_worker_fails_its_target_only(folder, tmp_path, cluster):
    rows = run_batch(folder, tmp_path / "out", BOOLEAN, scheduler=cluster, plan=crash_on_board_a)
    assert statuses(rows) == {**dict.fromkeys(GOOD - {"board-a.npy"}, "done"), "board-a.npy": "failed",
                              "broken.png": "failed"}
    assert [r.retryable for r in rows if r.name == "board-a.npy"] == [True]
    assert statuses(run_batch(folder, tmp_path / "out", BOOLEAN, scheduler=cluster))["board-a.npy"] == "done"
