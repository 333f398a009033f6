"""The HTTP service under load: N clients at once against ``carve serve`` on loopback.

Run: ``.venv/bin/python bench/bench_http_load.py [--clients 50] [--workers 2] [--queue 8]``.

It starts ``carve serve`` in a process of its own, times one request alone (the reference), then
lets ``--clients`` clients each plan one of a fixed set of small targets at once (the boolean
planner, 120 x 60 mm boards at 2 mm: the HTTP path and the job processes, not the NLP, are
measured): POST, retried 0.2 s after a 503; poll every 0.1 s until done; GET the plan. It prints
the throughput, the latencies from the first POST to the plan (p50, p95, max, and each as a
ratio to the request alone), the count of every status answered, and the server's resident
memory (its process and every process under it, from /proc) idle, at its peak and after.
"""

import argparse
import socket
import statistics
import subprocess
import sys
import threading
import time
from collections import Counter
from pathlib import Path

import httpx

BOARD = {"length_mm": 120, "width_mm": 60}
REQUESTS = [{"pattern": name, "pixel_mm": 2.0, "planner": "boolean", "board": BOARD}
            for name in ("flutes", "scallops", "rosette", "waves")]
POLL_S, RETRY_S = 0.1, 0.2


def process_tree_rss_mib(pid: int) -> float:
    """Resident memory (VmRSS, MiB) of ``pid`` and every process descended from it."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parents[int(stat.parent.name)] = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):   # it ended while it was read
            continue
    tree, grown = {pid}, True
    while grown:
        children = {child for child, parent in parents.items() if parent in tree} - tree
        tree |= children
        grown = bool(children)
    total_kib = 0
    for member in tree:
        try:
            lines = Path(f"/proc/{member}/status").read_text().splitlines()
        except OSError:
            continue
        total_kib += next((int(line.split()[1]) for line in lines if line.startswith("VmRSS:")), 0)
    return total_kib / 1024


class PeakMemory:
    """Samples the server's memory every 50 ms in a thread; ``peak_mib`` is the most seen."""

    def __init__(self, pid: int):
        self.pid, self.peak_mib = pid, 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(5)

    def _sample(self):
        while not self._stop.is_set():
            self.peak_mib = max(self.peak_mib, process_tree_rss_mib(self.pid))
            time.sleep(0.05)


def plan_once(base_url: str, body: dict, codes: Counter, lock: threading.Lock) -> float:
    """Seconds from the first POST to the plan in hand; every status answered goes into ``codes``."""
    def call(client, method, url, **options):
        response = client.request(method, url, **options)
        with lock:
            codes[response.status_code] += 1
        return response

    start = time.perf_counter()
    with httpx.Client(base_url=base_url, timeout=300) as client:
        while (response := call(client, "POST", "/plans", json=body)).status_code == 503:
            time.sleep(RETRY_S)
        response.raise_for_status()
        job = response.json()["job"]
        while call(client, "GET", f"/jobs/{job}").json()["status"] in ("queued", "running"):
            time.sleep(POLL_S)
        call(client, "GET", f"/plans/{job}").raise_for_status()
    return time.perf_counter() - start


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def start_server(port: int, workers: int, queue: int) -> subprocess.Popen:
    command = [sys.executable, "-m", "planner.cli", "serve", "--port", str(port), "--workers", str(workers),
               "--queue", str(queue), "--job-timeout-s", "120", "--max-jobs", "200"]
    server = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while True:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/health", timeout=5).status_code == 200:
                return server
        except httpx.TransportError:
            if server.poll() is not None or time.monotonic() > deadline:
                raise SystemExit("carve serve did not start") from None
            time.sleep(0.2)


def percentile(values, q: float) -> float:
    return statistics.quantiles(values, n=100, method="inclusive")[round(q) - 1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--queue", type=int, default=8)
    args = parser.parse_args()
    port = free_port()
    base_url = f"http://127.0.0.1:{port}"
    server = start_server(port, args.workers, args.queue)
    codes, lock = Counter(), threading.Lock()
    try:
        plan_once(base_url, REQUESTS[0], Counter(), lock)   # the fork server starts on the first job
        alone = statistics.median(plan_once(base_url, body, Counter(), lock) for body in REQUESTS)
        idle_mib = process_tree_rss_mib(server.pid)
        latencies = [None] * args.clients

        def client(k):
            latencies[k] = plan_once(base_url, REQUESTS[k % len(REQUESTS)], codes, lock)

        threads = [threading.Thread(target=client, args=(k,)) for k in range(args.clients)]
        with PeakMemory(server.pid) as memory:
            start = time.perf_counter()
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
            wall = time.perf_counter() - start
        after_mib = process_tree_rss_mib(server.pid)
    finally:
        server.terminate()
        server.wait(30)
    done = [t for t in latencies if t is not None]
    print(f"carve serve --workers {args.workers} --queue {args.queue}; {args.clients} clients at once, each one "
          f"plan of {len(REQUESTS)} small boolean targets; polls every {POLL_S} s, a 503 retried after {RETRY_S} s")
    print(f"reference: one request alone, median of {len(REQUESTS)}: {alone:.2f} s")
    print("| measure | value | / one request alone |")
    print("|---|---|---|")
    print(f"| plans done | {len(done)} of {args.clients} in {wall:.1f} s | |")
    print(f"| throughput | {len(done) / wall:.2f} plans/s | {len(done) / wall * alone:.2f} |")
    for name, value in (("p50", percentile(done, 50)), ("p95", percentile(done, 95)), ("max", max(done))):
        print(f"| latency {name} | {value:.2f} s | {value / alone:.1f} |")
    print(f"| statuses | {', '.join(f'{code}: {n}' for code, n in sorted(codes.items()))} | |")
    print(f"| server memory (RSS, with its job processes) | idle {idle_mib:.0f} MiB, peak {memory.peak_mib:.0f} MiB, "
          f"after {after_mib:.0f} MiB | peak / idle {memory.peak_mib / idle_mib:.2f} |")


if __name__ == "__main__":
    main()
