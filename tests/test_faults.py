"""Faults: a batch worker killed, the batch itself killed, an output that cannot be written, a
training run interrupted, a stroke whose solver fails. Each must end with the rest of the work
kept, a clear report, and a rerun that resumes rather than repeats."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from planner.batch import BatchSettings, plan_one, run_batch

BOOLEAN = BatchSettings("boolean", pixel_mm=1.0)
NAMES = ("a.npy", "b.npy", "c.npy", "d.npy")
CARVE = [sys.executable, "-m", "planner.cli"]


def groove_target(path: Path, column: int):
    """A 60 x 40 mm board at 1 mm with one groove 2 mm deep, 10 mm wide, starting at ``column``."""
    depth = np.zeros((40, 60))
    depth[15:25, column:column + 10] = 2.0
    np.save(path, depth)


@pytest.fixture()
def folder(tmp_path):
    targets = tmp_path / "targets"
    targets.mkdir()
    for k, name in enumerate(NAMES):
        groove_target(targets / name, 5 + 10 * k)
    return targets


def sigkill_on_c(source, settings):
    """The worker planning c.npy is killed outright (as the kernel's out-of-memory killer does)."""
    if Path(source).name == "c.npy":
        os.kill(os.getpid(), signal.SIGKILL)
    return plan_one(source, settings)


def statuses(rows) -> dict:
    return {row.name: row.status for row in rows}


def plan_mtimes(out: Path) -> dict:
    return {name: (out / name / "plan.json").stat().st_mtime_ns for name in NAMES if (out / name / "plan.json").exists()}


def test_a_sigkilled_pool_worker_fails_its_target_only_and_a_rerun_redoes_it_alone(folder, tmp_path):
    out = tmp_path / "out"
    rows = run_batch(folder, out, BOOLEAN, workers=2, plan=sigkill_on_c)
    assert statuses(rows) == {"a.npy": "done", "b.npy": "done", "c.npy": "failed", "d.npy": "done"}
    [killed] = [row for row in rows if row.status == "failed"]
    assert killed.retryable is True and "worker process died" in killed.reason
    summary = json.loads((out / "summary.json").read_text())
    assert summary["counts"] == {"done": 3, "skipped": 0, "failed": 1}
    assert json.loads((out / "c.npy" / "failed.json").read_text())["retryable"] is True
    kept = plan_mtimes(out)
    assert set(kept) == {"a.npy", "b.npy", "d.npy"}

    rerun = run_batch(folder, out, BOOLEAN, workers=2)
    assert statuses(rerun) == {"a.npy": "skipped", "b.npy": "skipped", "c.npy": "done", "d.npy": "skipped"}
    assert {name: t for name, t in plan_mtimes(out).items() if name != "c.npy"} == kept   # not planned again
    assert not (out / "c.npy" / "failed.json").exists()
    assert json.loads((out / "summary.json").read_text())["counts"] == {"done": 1, "skipped": 3, "failed": 0}


def test_a_killed_batch_keeps_what_it_finished_and_a_rerun_does_only_the_rest(folder, tmp_path):
    out = tmp_path / "out"
    command = [*CARVE, "batch", str(folder), "--out", str(out), "--planner", "boolean", "--pixel-mm", "1",
               "--workers", "1"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not (out / "a.npy" / "done.json").exists():
            assert process.poll() is None and time.monotonic() < deadline, "the batch ended before a target was done"
            time.sleep(0.02)
    finally:
        os.killpg(process.pid, signal.SIGKILL)   # the batch and its pool's worker, mid-run
        process.wait(30)
    finished = {name for name in NAMES if (out / name / "done.json").exists()}
    assert "a.npy" in finished and len(finished) < len(NAMES)
    for name in finished:   # whole: its temporary file was renamed into place before done.json
        json.loads((out / name / "plan.json").read_text())
    kept = plan_mtimes(out)

    rerun = run_batch(folder, out, BOOLEAN, workers=1)
    assert statuses(rerun) == {name: "skipped" if name in finished else "done" for name in NAMES}
    assert {name: plan_mtimes(out)[name] for name in finished} == {name: kept[name] for name in finished}
    assert not list(out.rglob("*.tmp"))   # what the kill left half-written is gone


def test_a_rerun_removes_the_temporary_files_a_killed_run_left(folder, tmp_path):
    out = tmp_path / "out"
    (out / "a.npy").mkdir(parents=True)
    stale = [out / "a.npy" / ".plan.json.k1lled.tmp", out / ".summary.json.k1lled.tmp"]
    for path in stale:
        path.write_text('{"cuts": [')
    run_batch(folder, out, BOOLEAN, workers=1)
    assert not any(path.exists() for path in stale)
    assert not list(out.rglob("*.tmp"))


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of 2 worker processes under nannies, that restart a killed worker."""
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("dask.distributed")
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])   # the workers cannot import this module
    # No retries, so that the death reaches the batch at once (a production cluster retries it first).
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        local = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with local:
        yield local.scheduler_address
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


@pytest.mark.slow
def test_a_sigkilled_dask_worker_fails_its_target_only_and_a_rerun_redoes_it(folder, tmp_path, cluster):
    out = tmp_path / "out"
    rows = run_batch(folder, out, BOOLEAN, scheduler=cluster, plan=sigkill_on_c)
    assert statuses(rows) == {"a.npy": "done", "b.npy": "done", "c.npy": "failed", "d.npy": "done"}
    assert [row.retryable for row in rows if row.status == "failed"] == [True]
    assert json.loads((out / "summary.json").read_text())["counts"] == {"done": 3, "skipped": 0, "failed": 1}
    kept = plan_mtimes(out)
    rerun = run_batch(folder, out, BOOLEAN, scheduler=cluster)
    assert statuses(rerun) == {"a.npy": "skipped", "b.npy": "skipped", "c.npy": "done", "d.npy": "skipped"}
    assert {name: t for name, t in plan_mtimes(out).items() if name != "c.npy"} == kept
