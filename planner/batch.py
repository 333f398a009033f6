"""Planning every target of a folder, on a local process pool or a Dask cluster.

A batch plans the target files of a folder (the suffixes of :data:`targets.io.READERS`; hidden
files ignored) and the lines of its ``patterns.txt``, if present: one ``pattern:NAME`` a line,
blank lines and ``#`` comments ignored, a pattern listed twice refused. Each target is planned by
one process (pools do not nest) and carved on the virtual workshop (simulated, seed 0) into ``OUT/<name>/``, ``<name>``
being the input's name in letters, digits and ``-_.``: ``plan.json``, ``evaluation.json`` and,
last, ``done.json`` with the input's SHA-256 (of the file's bytes, or of the pattern's spec)
and the settings. A rerun skips the targets whose ``done.json`` matches both. A target that
fails gets ``failed.json`` with a one-line reason; ``retryable`` marks a worker that died.

On a cluster the workers read the targets and the bundle at the paths the client gives (a
shared filesystem) and send the results back: only the client writes into ``OUT``.
"""

import concurrent.futures
import hashlib
import json
import os
import re
import time
from collections import deque
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass
from pathlib import Path

from tqdm import tqdm

from planner.errors import PlannerError
from planner.panel import PLANNERS
from robot_model.errors import CarvingError
from robot_model.files import MiB, atomic_output, bounded_input, file_sha256
from targets.io import MAX_TARGET_BYTES, PATTERN_PREFIX, READERS

PATTERN_LIST = "patterns.txt"
SHOWN_LINE_CHARACTERS = 80
"""The longest line of the pattern list a refusal shows whole: the longest pattern name and more."""
MAX_PATTERN_LIST_BYTES = MiB
"""The largest patterns.txt read: tens of thousands of lines, far more patterns than there are."""
SUMMARY = "summary.json"
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]")
_OUTPUTS = ("done.json", "failed.json", "plan.json", "evaluation.json")
_LOST = "its worker process died while planning it (killed, crashed or out of memory)"


@dataclass(frozen=True)
class BatchSettings:
    """How every target is planned, as ``carve plan`` takes it; ``depth_mm`` applies to PNG
    targets and patterns only (the other formats carry their own depths), and ``models`` is a
    bundle folder or None for the shipped one."""

    planner: str = "learned"
    models: str | None = None
    pixel_mm: float | None = None
    depth_mm: float | None = None


@dataclass(frozen=True)
class BatchTarget:
    """One input: its output folder's name, its source (a path or a pattern spec) and SHA-256."""

    name: str
    source: str
    sha256: str | None


@dataclass(frozen=True)
class TargetResult:
    """What became of one target: ``status`` is ``done``, ``skipped`` or ``failed``.

    ``time_s`` is the time spent on it in this run (None when skipped); ``rmse_mm`` (over the
    board), ``region_rmse_mm`` (over the target region), ``coverage`` and ``tool_damaging_frames``
    are simulated, on the virtual workshop (:class:`targets.metrics.SurfaceError`). A target
    skipped as done by an earlier release has no region RMSE or coverage recorded: None.
    """

    name: str
    source: str
    status: str
    cuts: int | None = None
    rmse_mm: float | None = None
    tool_damaging_frames: int | None = None
    time_s: float | None = None
    reason: str | None = None
    retryable: bool | None = None
    region_rmse_mm: float | None = None
    coverage: float | None = None


def safe_names(raw_names) -> list:
    """Output folder names for input names: ``[A-Za-z0-9._-]`` only, distinct even on a
    case-insensitive filesystem, never hidden, ``.``, ``..`` or the summary's name.

    Examples
    --------
    >>> safe_names(["a b.npy", "a_b.npy", "../x.png", "pattern:flutes", "A_B.NPY"])
    ['a_b.npy', 'a_b.npy-2', '___x.png', 'pattern_flutes', 'A_B.NPY-3']
    """
    taken, names = {SUMMARY}, []
    for raw in raw_names:
        base = _UNSAFE.sub("_", raw)[:100]
        base = "_" * (len(base) - len(base.lstrip("."))) + base.lstrip(".") or "_"
        name, k = base, 1
        while name.lower() in taken:
            k += 1
            name = f"{base}-{k}"
        taken.add(name.lower())
        names.append(name)
    return names


def find_targets(folder) -> list:
    """The :class:`BatchTarget` of ``folder``: its files by name, then its patterns."""
    folder = Path(folder)
    if not folder.is_dir():
        raise PlannerError(f"target folder {folder} does not exist or is not a folder")
    # A folder named like a target is passed over (a batch's own output folders are); a pipe or a device
    # is refused by name here, since hashing it would block or never end.
    files = sorted(bounded_input(p, MAX_TARGET_BYTES, "target file", PlannerError) for p in folder.iterdir()
                   if p.suffix.lower() in READERS and not p.name.startswith(".") and not p.is_dir())
    sources = [(p.name, str(p.absolute()), _sha256_of_file(p)) for p in files]
    patterns = folder / PATTERN_LIST
    if patterns.is_dir():
        raise PlannerError(f"pattern list {patterns} is a folder, not a file")
    if patterns.exists():
        bounded_input(patterns, MAX_PATTERN_LIST_BYTES, "pattern list", PlannerError)
        specs = {}   # spec: its line
        for number, line in enumerate(patterns.read_text(encoding="utf-8", errors="replace").splitlines(), start=1):
            spec = line.strip()
            if spec and not spec.startswith("#"):
                if not spec.startswith(PATTERN_PREFIX):
                    raise PlannerError(f"line {number} of {patterns} is {_shown_line(spec)}; each line must be "
                                       f"{PATTERN_PREFIX}NAME, blank, or a # comment")
                if spec in specs:   # planned once, it would read as the list's lines all done
                    raise PlannerError(f"line {number} of {patterns} is {_shown_line(spec)}, as line {specs[spec]} is; list "
                                       "each pattern once")
                specs[spec] = number
        sources += [(spec, spec, hashlib.sha256(spec.encode("utf-8")).hexdigest()) for spec in specs]
    if not sources:
        raise PlannerError(f"target folder {folder} holds no targets ({', '.join(READERS)} files, or {PATTERN_LIST})")
    names = safe_names(raw for raw, _, _ in sources)
    return [BatchTarget(name, source, sha) for name, (_, source, sha) in zip(names, sources)]


def plan_one(source: str, settings: BatchSettings) -> dict:
    """A batch's work on one target: plan it with one process and carve it on the workshop.

    Returns ``{"plan": contract 2 as a dict, "evaluation": the simulated evaluation as a
    dict}``; bad input raises the package's errors.
    """
    from planner.api import plan_target

    takes_depth = source.startswith(PATTERN_PREFIX) or source.lower().endswith(".png")
    carving = plan_target(source, settings.models, settings.planner, settings.pixel_mm,
                          settings.depth_mm if takes_depth else None, workers=1)
    evaluation, _ = carving.carve_on_workshop(seed=0)
    return {"plan": carving.plan.to_dict(), "evaluation": evaluation.to_dict()}


def run_batch(folder, out, settings: BatchSettings = BatchSettings(), scheduler: str | None = None,
              workers: int | None = None, plan=plan_one, progress: bool = False) -> list:
    """Plan every target of ``folder`` into ``out``; returns a :class:`TargetResult` per target.

    Parameters
    ----------
    folder, out : str or Path
    settings : BatchSettings
    scheduler : str, optional
        A Dask scheduler's address: plan on its cluster (the ``batch`` extra), not locally.
    workers : int, optional
        Processes of the local pool (default: every core).
    plan : callable
        ``plan(source, settings) -> dict`` as :func:`plan_one` (the default), run in the
        workers, so a module-level function.
    progress : bool
        A progress bar over the targets on standard error.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "patterns.txt").write_text("pattern:flutes\\n")
    >>> settings = BatchSettings("boolean", pixel_mm=2.0)
    >>> [(r.name, r.status, r.cuts) for r in run_batch(folder, folder / "out", settings, workers=1)]
    [('pattern_flutes', 'done', 24)]
    >>> [r.status for r in run_batch(folder, folder / "out", settings, workers=1)]
    ['skipped']
    """
    if settings.planner not in PLANNERS:
        raise PlannerError(f"planner {settings.planner!r} is unknown; choose one of {', '.join(PLANNERS)}")
    if workers is not None and (scheduler is not None or workers < 1):
        raise PlannerError(f"workers is {workers}; it sizes the local pool, so it must be >= 1 and not given "
                           "with a scheduler, whose cluster has its own workers")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise PlannerError(f"batch output {out} is a file, not a folder; give a folder (created if missing)")
    if out.is_dir() and Path(folder).is_dir() and os.path.samefile(out, folder):
        raise PlannerError(f"batch output {out} is the target folder {folder} itself; give another folder, or a "
                           "target a.npy would meet its own output folder a.npy")
    targets = find_targets(folder)
    recorded = _fingerprint(settings)
    results, pending = {}, deque()
    for target in targets:
        done = _read_json(out / target.name / "done.json")
        if done and done.get("input_sha256") == target.sha256 and done.get("settings") == recorded:
            results[target.name] = TargetResult(target.name, target.source, "skipped", done.get("cuts"),
                                                done.get("rmse_mm"), done.get("tool_damaging_frames"),
                                                region_rmse_mm=done.get("region_rmse_mm"),
                                                coverage=done.get("coverage"))
        else:
            pending.append(target)
    backend = _Workers(scheduler, workers, len(pending))
    bar = tqdm(total=len(targets), initial=len(results), unit="target", desc="batch", disable=not progress)
    try:
        out.mkdir(parents=True, exist_ok=True)   # only once the workers are there: a dead scheduler leaves nothing
        _remove_stale_temporaries(out)
        for target in pending:
            _clear(out / target.name)
        in_flight, suspects = {}, deque()
        while pending or suspects or in_flight:
            if suspects and not in_flight:
                # A dead worker took the others' tasks down too: run alone, a suspect lost again
                # is the one that killed it.
                target = suspects.popleft()
                in_flight[backend.submit(_run_target, plan, target.source, settings)] = (target, True)
            while pending and not suspects and len(in_flight) < backend.capacity:
                target = pending.popleft()
                in_flight[backend.submit(_run_target, plan, target.source, settings)] = (target, False)
            for future in concurrent.futures.wait(in_flight, return_when="FIRST_COMPLETED").done:
                target, alone = in_flight.pop(future)
                outcome = backend.outcome(future)
                if outcome["status"] == "lost" and not alone:
                    suspects.append(target)
                else:
                    results[target.name] = _record(out / target.name, target, outcome, recorded)
                    bar.update()
    finally:
        bar.close()
        backend.close()
    rows = [results[t.name] for t in targets]
    counts = {status: sum(r.status == status for r in rows) for status in ("done", "skipped", "failed")}
    _write_json(out / SUMMARY, {"simulated": True, "settings": recorded, "counts": counts,
                                "targets": [asdict(r) for r in rows]})
    return rows


def _run_target(plan, source, settings) -> dict:
    """In the worker: any error becomes a one-line reason, so that none has to travel pickled."""
    start = time.perf_counter()
    try:
        outcome = {"status": "done", **plan(source, settings)}
    except Exception as error:
        outcome = {"status": "failed", "reason": _one_line(error)}
    return outcome | {"time_s": time.perf_counter() - start}


def _record(folder: Path, target: BatchTarget, outcome: dict, recorded: dict) -> TargetResult:
    folder.mkdir(exist_ok=True)
    about = {"source": target.source, "input_sha256": target.sha256}
    if outcome["status"] != "done":
        retryable = outcome["status"] == "lost"
        reason = _LOST if retryable else outcome["reason"]
        _write_json(folder / "failed.json", about | {"reason": reason, "retryable": retryable})
        return TargetResult(target.name, target.source, "failed", time_s=outcome.get("time_s"), reason=reason,
                            retryable=retryable)
    plan, evaluation = outcome["plan"], outcome["evaluation"]
    _write_json(folder / "plan.json", plan)
    _write_json(folder / "evaluation.json", evaluation)
    surface = evaluation["surface"]
    found = {"cuts": len(plan["cuts"]), "rmse_mm": surface["rmse_mm"], "region_rmse_mm": surface["region_rmse_mm"],
             "coverage": surface["coverage"], "tool_damaging_frames": evaluation["tool_damaging_frames"],
             "time_s": outcome["time_s"]}
    _write_json(folder / "done.json", about | {"settings": recorded, "simulated": True} | found)
    return TargetResult(target.name, target.source, "done", **found)


def _fingerprint(settings: BatchSettings) -> dict:
    """What besides the input decides a plan: a rerun with other settings redoes every target."""
    bundle = None
    if settings.planner != "boolean":
        from nets.bundle import MANIFEST, ModelBundle
        from nets.default_bundle import DEFAULT_BUNDLE_DIR

        folder = Path(settings.models or DEFAULT_BUNDLE_DIR)
        ModelBundle.load(folder)   # a bad bundle is refused here, once, not by every target
        bundle = file_sha256(folder / MANIFEST)
    return {"planner": settings.planner, "pixel_mm": settings.pixel_mm, "depth_mm": settings.depth_mm,
            "bundle_manifest_sha256": bundle}


class _Workers:
    """A local process pool, or a Dask cluster behind the same ``concurrent.futures`` interface."""

    def __init__(self, scheduler: str | None, workers: int | None, n_tasks: int):
        self._client, self._owner = None, {}
        if scheduler is None:
            self.capacity = workers or os.cpu_count() or 1   # no more in flight than run: few suspects
            self.lost = (BrokenProcessPool,)
            self._executor = concurrent.futures.ProcessPoolExecutor(self.capacity)
            return
        try:
            from dask.distributed import Client, KilledWorker
        except ImportError as error:
            raise PlannerError(f"--scheduler needs Dask's distributed scheduler ({error.name} is missing); "
                               "install the batch extra: pip install 'adaptive-carving[batch]'") from None
        try:
            self._client = Client(scheduler)
        except (OSError, ValueError) as error:
            raise PlannerError(f"cannot reach the Dask scheduler at {scheduler!r}: {_one_line(error)}") from None
        self._executor = self._client.get_executor(pure=False, retries=0)
        self.capacity = max(n_tasks, 1)   # all at once: the scheduler balances them, and scales on them
        self.lost = (KilledWorker, concurrent.futures.CancelledError)

    def submit(self, *args) -> concurrent.futures.Future:
        try:
            future = self._executor.submit(*args)
        except BrokenProcessPool:   # a worker died since the last wait; its futures report it
            self._replace(self._executor)
            future = self._executor.submit(*args)
        self._owner[future] = self._executor
        return future

    def outcome(self, future) -> dict:
        executor = self._owner.pop(future)
        try:
            return future.result()
        except self.lost:
            self._replace(executor)
            return {"status": "lost"}
        except Exception as error:
            return {"status": "failed", "reason": _one_line(error)}

    def close(self):
        if self._client is None:
            self._executor.shutdown(cancel_futures=True)
        else:
            self._executor.shutdown(wait=False)
            self._client.close()

    def _replace(self, executor):
        if self._client is None and executor is self._executor:   # once per dead pool
            executor.shutdown(wait=True, cancel_futures=True)
            self._executor = concurrent.futures.ProcessPoolExecutor(self.capacity)


def _clear(folder: Path):
    """Remove what an earlier run left for a target about to be redone, its status first."""
    for name in _OUTPUTS:
        (folder / name).unlink(missing_ok=True)
    _remove_stale_temporaries(folder)


def _remove_stale_temporaries(folder: Path):
    """The temporary files of a run killed while it wrote them (a kill leaves no time to remove them)."""
    for name in (*_OUTPUTS, SUMMARY):
        for stale in folder.glob(f".{name}.*.tmp"):
            stale.unlink(missing_ok=True)


def _shown_line(spec: str) -> str:
    """A line of the pattern list as a refusal shows it: whole up to ``SHOWN_LINE_CHARACTERS``, else its start,
    its end and its length, as the dataset reader shows a long cell (a line of 100 kB is no one-line refusal)."""
    if len(spec) <= SHOWN_LINE_CHARACTERS:
        return repr(spec)
    return f"{spec[:40]!r}...{spec[-8:]!r} ({len(spec)} characters)"


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split()) or "no message"
    return (text if isinstance(error, CarvingError) else f"{type(error).__name__}: {text}")[:300]


def _sha256_of_file(path: Path) -> str | None:
    try:
        return file_sha256(path)
    except OSError:
        return None   # unreadable: its worker fails to read it too, and records why


def _read_json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _write_json(path: Path, data):
    with atomic_output(path, encoding="utf-8") as file:
        json.dump(data, file, indent=1, allow_nan=False)
