"""The HTTP service under load on loopback: many concurrent plan requests against its documented
limits (workers, a bounded queue answering 503, 413, 504), memory that stays bounded, and no
request that reaches a path of its choosing."""

import os
import threading
import time
from collections import Counter
from pathlib import Path

import httpx
import pytest
from test_http import live_server, png_bytes, submit, wait

import planner.service.results
from planner.evaluate import evaluate_plan
from planner.service import ServiceSettings

WORKERS, QUEUE = 2, 6
LIMIT_BYTES = 64 * 1024
BOARD = {"length_mm": 120, "width_mm": 60}
SMALL_PLANS = [{"pattern": name, "pixel_mm": 2.0, "planner": "boolean", "board": BOARD}
               for name in ("flutes", "scallops", "rosette", "waves")]
# Ten times the default board's area: far past the 30 s job limit below on any machine (the default board's
# waves at 1 mm came to plan inside it once the planner got faster, 2026-12-25).
SLOW = {"pattern": "waves", "pixel_mm": 1.0, "planner": "learned", "board": {"length_mm": 1000, "width_mm": 600}}
DOCUMENTED = {200, 202, 404, 409, 413, 422, 503, 504}


@pytest.fixture(scope="module")
def loaded():
    """A server with 2 workers, a queue of 6, 60 jobs kept, 64 KiB uploads, 30 s per job."""
    # No rate limit: the 50 clients share one address (test_http.py tests the limit).
    settings = ServiceSettings(workers=WORKERS, queue_size=QUEUE, max_jobs=60, max_upload_bytes=LIMIT_BYTES,
                               job_timeout_s=30.0, client_requests=None, client_plans=None)
    with live_server(settings) as live:
        yield live


class Load:
    """Concurrent clients, each with its own connection, and every status they were answered."""

    def __init__(self, base_url: str):
        self.base_url, self.codes, self.lock = base_url, Counter(), threading.Lock()
        self.retry_after_missing = 0

    def call(self, client, method, url, **options) -> httpx.Response:
        response = client.request(method, url, **options)
        with self.lock:
            self.codes[response.status_code] += 1
            if response.status_code == 503 and not response.headers.get("retry-after", "").isdigit():
                self.retry_after_missing += 1
        return response

    def plan(self, body: dict, results=("",)) -> str:
        """POST until accepted (a 503 is retried after 0.2 s), wait for the job, fetch ``results``."""
        with httpx.Client(base_url=self.base_url, timeout=120) as client:
            deadline = time.monotonic() + 120
            while (response := self.call(client, "POST", "/plans", json=body)).status_code == 503:
                assert time.monotonic() < deadline, "still refused after 120 s"
                time.sleep(0.2)
            assert response.status_code == 202, response.text
            job = response.json()["job"]
            while (status := self.call(client, "GET", f"/jobs/{job}").json()["status"]) in ("queued", "running"):
                assert time.monotonic() < deadline, f"job {job} still {status} after 120 s"
                time.sleep(0.25)   # 50 clients polling at 4 Hz: 200 requests/s, well below what the server holds
            for path in results:
                self.call(client, "GET", f"/plans/{job}{path}")
            return status

    def run(self, bodies, results=("",)) -> list:
        outcomes = [None] * len(bodies)

        def one(k):
            outcomes[k] = self.plan(bodies[k], results)

        threads = [threading.Thread(target=one, args=(k,)) for k in range(len(bodies))]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(300)
        return outcomes


class Watch:
    """Polls /health while a load runs: the most jobs seen running and queued at once."""

    def __init__(self, client):
        self.client, self.running, self.queued = client, 0, 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._poll, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(10)

    def _poll(self):
        while not self._stop.is_set():
            jobs = self.client.get("/health").json()["jobs"]
            self.running, self.queued = max(self.running, jobs["running"]), max(self.queued, jobs["queued"])
            time.sleep(0.02)


def process_tree(pid: int) -> set:
    """``pid`` and every process descended from it, from /proc."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parents[int(stat.parent.name)] = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):   # a process that ended while it was read
            continue
    tree, grown = {pid}, True
    while grown:
        children = {child for child, parent in parents.items() if parent in tree} - tree
        tree |= children
        grown = bool(children)
    return tree


def rss_mib(pids) -> float:
    """Resident memory of these processes together (VmRSS, MiB)."""
    total_kib = 0
    for pid in pids:
        try:
            lines = Path(f"/proc/{pid}/status").read_text().splitlines()
        except OSError:
            continue
        total_kib += next((int(line.split()[1]) for line in lines if line.startswith("VmRSS:")), 0)
    return total_kib / 1024


needs_proc = pytest.mark.skipif(not Path("/proc/self/status").is_file(), reason="no /proc to read memory from")


@needs_proc
@pytest.mark.slow
@pytest.mark.alone
def test_fifty_concurrent_plans_keep_to_the_limits_and_memory_stays_bounded(loaded):
    _, client = loaded
    load = Load(str(client.base_url))
    bodies = [SMALL_PLANS[k % len(SMALL_PLANS)] for k in range(50)]
    with Watch(client) as watch:
        assert load.run(bodies) == ["done"] * 50   # every request planned in the end
    processes = process_tree(os.getpid())   # the server (this process, its thread) and its fork server
    after_first = rss_mib(processes)
    with Watch(client) as second:
        assert load.run(bodies, results=("", "/evaluation", "/rapid")) == ["done"] * 50
    after_second = rss_mib(process_tree(os.getpid()))

    assert set(load.codes) <= {200, 202, 503}, load.codes
    assert load.codes[503] > 0 and load.retry_after_missing == 0   # 50 at once is more than 2 + 6: refused, not kept
    assert load.codes[202] == 100 and load.codes[200] >= 100 + 50 + 150   # polls, and the results asked for
    assert max(watch.running, second.running) <= WORKERS and max(watch.queued, second.queued) <= QUEUE
    # 100 jobs went through, 60 are kept: the second round's memory replaces the first's.
    assert sum(client.get("/health").json()["jobs"].values()) == 60
    assert after_second - after_first < 64, (after_first, after_second)
    assert process_tree(os.getpid()) <= processes   # every job's process has ended


@pytest.mark.slow
@pytest.mark.alone
def test_a_mixed_load_answers_only_documented_statuses(loaded, tmp_path):
    _, client = loaded
    load = Load(str(client.base_url))
    too_large = {"file": ("big.npy", b"\x93NUMPY" + bytes(2 * LIMIT_BYTES))}
    outcomes, refused = {}, Counter()

    def upload(k):
        with httpx.Client(base_url=str(client.base_url), timeout=60) as own:
            refused[load.call(own, "POST", "/plans", files=too_large).status_code] += 1

    threads = [threading.Thread(target=upload, args=(k,)) for k in range(8)]
    threads.append(threading.Thread(target=lambda: outcomes.update(
        plans=load.run(SMALL_PLANS * 3 + [SLOW] * 3, results=("", "/evaluation", "/rapid")))))
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(300)
    assert refused == {413: 8}
    assert Counter(outcomes["plans"]) == {"done": 12, "timeout": 3}
    assert load.codes[504] == 9   # the three results of each timed-out job
    assert set(load.codes) <= DOCUMENTED and not {code for code in load.codes if code >= 500} - {503, 504}


TRAVERSAL = ["../../etc/passwd", "..%2F..%2Fetc%2Fpasswd", "%2e%2e%2f%2e%2e%2fetc%2fpasswd", "/etc/passwd",
             "..\\..\\windows\\win.ini", "%00", "0123456789abcdef0123456789abcdef%00.json",
             "0123456789abcdef0123456789abcdef/../../../etc/passwd"]


@pytest.mark.parametrize("path", ["/jobs/{}", "/plans/{}", "/plans/{}/evaluation", "/plans/{}/rapid"])
def test_ids_that_try_to_name_a_path_are_404(loaded, path):
    _, client = loaded
    for job in TRAVERSAL:
        response = client.get(path.format(job))
        assert response.status_code == 404, (job, response.text)
        assert "root:" not in response.text


@pytest.mark.parametrize("body", [
    {"pattern": "../../etc/passwd"}, {"pattern": "/etc/passwd"}, {"pattern": "flutes\x00.png"},
    {"pattern": "pattern:flutes"}, {"pattern": "%2e%2e%2fflutes"}, {"pattern": "flutes", "planner": "../learned"},
])
def test_pattern_names_that_try_to_name_a_path_are_422(loaded, body):
    _, client = loaded
    response = client.post("/plans", json=body)
    assert response.status_code == 422 and response.json()["detail"].split(":")[0] in ("pattern", "planner")


@pytest.mark.parametrize("query", [{"robot": "../../etc/passwd"}, {"robot": "/etc/passwd"}, {"format": "../json"}])
def test_result_options_that_try_to_name_a_path_are_422(loaded, query):
    _, client = loaded
    job = submit(client, **SMALL_PLANS[0])
    assert wait(client, job)["status"] == "done"
    response = client.get(f"/plans/{job}/rapid", params=query)
    assert response.status_code == 422 and "root:" not in response.text


@pytest.mark.parametrize("name", ["..%2F..%2Fplanted.png", "%2e%2e%2fplanted.png", "planted\x00.png",
                                  "../planted.png", "/tmp/planted.png", "..\\planted.png"])
def test_upload_names_never_become_paths(loaded, tmp_path, name):
    app, client = loaded
    uploads = app.state.uploads.directory
    response = client.post("/plans", files={"file": (name, png_bytes(tmp_path))},
                           data={"pixel_mm": "2", "depth_mm": "3", "planner": "boolean"})
    assert response.status_code == 202, response.text
    assert wait(client, response.json()["job"])["status"] == "done"
    assert not [path for path in uploads.parent.iterdir() if "planted" in path.name]   # nothing beside the folder
    assert not list(uploads.iterdir())   # and the upload itself is gone once read


def test_results_are_computed_at_most_workers_at_once(loaded, monkeypatch):
    _, client = loaded
    jobs = [submit(client, **SMALL_PLANS[k % len(SMALL_PLANS)]) for k in range(WORKERS + QUEUE)]
    assert all(wait(client, job)["status"] == "done" for job in jobs)
    active, peak, lock = [0], [0], threading.Lock()

    def slow_evaluation(*args, **options):
        with lock:
            active[0] += 1
            peak[0] = max(peak[0], active[0])
        try:
            time.sleep(0.2)   # long enough that unbounded requests would overlap
            return evaluate_plan(*args, **options)
        finally:
            with lock:
                active[0] -= 1

    monkeypatch.setattr(planner.service.results, "evaluate_plan", slow_evaluation)
    load = Load(str(client.base_url))

    def ask(job, seed):
        with httpx.Client(base_url=str(client.base_url), timeout=60) as own:
            load.call(own, "GET", f"/plans/{job}/evaluation", params={"seed": seed})

    threads = [threading.Thread(target=ask, args=(job, seed)) for job in jobs for seed in (11, 12)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(120)
    assert load.codes == {200: len(threads)} and peak[0] == WORKERS
