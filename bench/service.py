"""Benchmark: the running service under N concurrent clients.

Starts ``celtic serve`` on a free loopback port with a temporary database and data
directory, creates one design, then measures requests per second and p50/p99
latency with N client threads for

* ``GET /healthz`` — the baseline: routing, JSON, a database ping;
* ``GET /v1/designs/{id}/thumbnail.png`` — a cached render (warmed once first);
* ``POST /v1/render?format=png&size=256`` — an uncached render: every request has a
  different palette colour, so every one is rendered by the worker pool.

A ``503`` (render slots busy) is retried after a short back-off, as a patient client
would, and counted; the latency then runs from the first attempt. It prints the figures
with their ratios to the baseline measured in the same run (ratios
stay meaningful on a shared, noisy machine where absolute figures do not). The
server is stopped at the end, whatever happens.

    python bench/service.py [--clients 8] [--duration 5] [--max-requests 5000]
    python bench/service.py --url http://127.0.0.1:8000   # an already running server
"""

from __future__ import annotations

import argparse
import contextlib
import os
import random
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
DESIGN = {"name": "bench", "tags": [], "genotype": {"grid": {"width": 8, "height": 8}}}
STARTUP_S = 90.0


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def running_server(workdir: Path) -> Iterator[str]:
    """``celtic serve`` in a subprocess on a free port; stopped on exit."""
    port = free_port()
    log_path = workdir / "server.log"
    env = dict(os.environ, CELTIC_DATA_DIR=str(workdir / "data"))
    cmd = [sys.executable, "-m", "service.cli", "serve", "--host", "127.0.0.1",
           "--port", str(port), "--db", str(workdir / "bench.db")]
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + STARTUP_S
        while True:
            if proc.poll() is not None:
                raise SystemExit(f"the server exited with status {proc.returncode}:\n"
                                 + log_path.read_text(errors="replace")[-4000:])
            if time.monotonic() > deadline:
                raise SystemExit(f"the server did not answer /healthz in {STARTUP_S:g} s:\n"
                                 + log_path.read_text(errors="replace")[-4000:])
            try:
                if httpx.get(f"{url}/healthz", timeout=2).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            time.sleep(0.2)
        yield url
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)  # uvicorn's graceful shutdown
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


@dataclass
class Result:
    name: str
    latencies: list[float] = field(default_factory=list)
    errors: int = 0
    busy: int = 0  # 503 answers, retried
    first_error: str = ""
    wall_s: float = 0.0

    @property
    def count(self) -> int:
        return len(self.latencies)

    @property
    def rps(self) -> float:
        return self.count / self.wall_s if self.wall_s else 0.0

    def percentile(self, q: float) -> float:
        """Nearest-rank percentile in milliseconds."""
        if not self.latencies:
            return float("nan")
        ordered = sorted(self.latencies)
        rank = max(0, min(len(ordered) - 1, round(q / 100 * len(ordered) + 0.5) - 1))
        return 1000 * ordered[rank]


def _backoff(response: httpx.Response) -> float:
    try:
        return min(0.25, max(0.01, float(response.headers.get("retry-after", ""))))
    except ValueError:
        return 0.05


Request = Callable[[httpx.Client, int], httpx.Response]


def run_phase(name: str, url: str, request: Request, *, clients: int, duration_s: float,
              max_requests: int) -> Result:
    """``clients`` threads, each with its own keep-alive connection, issue requests
    until ``duration_s`` has passed or ``max_requests`` have been sent in all."""
    result = Result(name)
    lock = threading.Lock()
    counter = iter(range(max_requests))
    start = threading.Barrier(clients + 1)
    stop_at = [0.0]

    def client() -> None:
        with httpx.Client(base_url=url, timeout=60) as http:
            start.wait()
            while time.perf_counter() < stop_at[0]:
                with lock:
                    i = next(counter, None)
                if i is None:
                    return
                t0 = time.perf_counter()
                busy = 0
                try:
                    while True:
                        response = request(http, i)
                        if response.status_code != 503 or time.perf_counter() >= stop_at[0]:
                            break
                        # Busy: back off as told (briefly) and try again; the latency
                        # is the patient client's, from first attempt to answer.
                        busy += 1
                        time.sleep(_backoff(response))
                    status = response.status_code
                    why = f"{status} {response.text[:200]}"
                except httpx.HTTPError as e:
                    status, why = 0, repr(e)
                elapsed = time.perf_counter() - t0
                with lock:
                    result.busy += busy
                    if status == 503:
                        result.busy += 1  # still busy when the phase ended: not a failure
                    elif 200 <= status < 400:
                        result.latencies.append(elapsed)
                    else:
                        result.errors += 1
                        result.first_error = result.first_error or why

    threads = [threading.Thread(target=client, daemon=True) for _ in range(clients)]
    for t in threads:
        t.start()
    stop_at[0] = time.perf_counter() + duration_s
    t0 = time.perf_counter()
    start.wait()
    for t in threads:
        t.join(timeout=duration_s + 120)
    result.wall_s = time.perf_counter() - t0
    return result


def create_design(url: str) -> str:
    response = httpx.post(f"{url}/v1/designs", json=DESIGN, timeout=60)
    if response.status_code != 201:
        raise SystemExit(f"POST /v1/designs answered {response.status_code}: {response.text}")
    return response.json()["id"]


def bench(url: str, args: argparse.Namespace) -> list[Result]:
    design_id = create_design(url)
    thumb = f"/v1/designs/{design_id}/thumbnail.png"
    salt = random.randrange(1 << 24)

    def healthz(http: httpx.Client, i: int) -> httpx.Response:
        return http.get("/healthz")

    def thumbnail(http: httpx.Client, i: int) -> httpx.Response:
        return http.get(thumb)

    def uncached(http: httpx.Client, i: int) -> httpx.Response:
        colour = f"#{(salt + i) % (1 << 24):06x}"
        genotype = dict(DESIGN["genotype"], style={"palette": [colour, "#d9a521"]})
        return http.post("/v1/render", params={"format": "png", "size": 256},
                         json={"kind": "designs", "genotype": genotype})

    with httpx.Client(base_url=url, timeout=60) as http:  # warm: first render, caches
        for path in ("/healthz", thumb):
            r = http.get(path)
            if r.status_code != 200:
                raise SystemExit(f"GET {path} answered {r.status_code}: {r.text[:500]}")
        r = uncached(http, -1)
        if r.status_code != 200:
            raise SystemExit(f"POST /v1/render answered {r.status_code}: {r.text[:500]}")

    phases = [("GET /healthz", healthz), (f"GET {thumb.replace(design_id, '{id}')}", thumbnail),
              ("POST /v1/render (uncached png 256)", uncached)]
    results = []
    for name, request in phases:
        print(f"  {name} ...", file=sys.stderr, flush=True)
        results.append(run_phase(name, url, request, clients=args.clients,
                                 duration_s=args.duration, max_requests=args.max_requests))
    return results


def report(results: list[Result], clients: int) -> None:
    base = results[0]
    print(f"{clients} concurrent clients, loopback")
    print(f"{'endpoint':<42} {'reqs':>6} {'err':>4} {'503':>5} {'req/s':>9} {'p50 ms':>9}"
          f" {'p99 ms':>9} {'req/s ÷ base':>13} {'p50 × base':>11}")
    for r in results:
        rps_ratio = r.rps / base.rps if base.rps else float("nan")
        p50_ratio = r.percentile(50) / base.percentile(50)
        print(f"{r.name:<42} {r.count:>6} {r.errors:>4} {r.busy:>5} {r.rps:>9.1f}"
              f" {r.percentile(50):>9.2f} {r.percentile(99):>9.2f}"
              f" {rps_ratio:>13.3f} {p50_ratio:>11.1f}")
    for r in results:
        if r.errors:
            print(f"first error of {r.name}: {r.first_error}")
    print("reqs: answered 2xx; err: failed; 503: busy answers, retried after a short "
          "back-off (latency counts from the first attempt)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=8, help="concurrent clients (8)")
    parser.add_argument("--duration", type=float, default=5.0,
                        help="seconds per endpoint (5)")
    parser.add_argument("--max-requests", type=int, default=5000,
                        help="at most this many requests per endpoint (5000)")
    parser.add_argument("--url", help="bench this running server instead of starting one "
                                      "(loopback only)")
    args = parser.parse_args()
    if args.url:
        host = httpx.URL(args.url).host
        if host not in ("127.0.0.1", "localhost", "::1"):
            raise SystemExit(f"--url must be a loopback address, got {host}")
        report(bench(args.url, args), args.clients)
        return
    with tempfile.TemporaryDirectory(prefix="celtic-bench-") as tmp, \
            running_server(Path(tmp)) as url:
        results = bench(url, args)
    report(results, args.clients)


if __name__ == "__main__":
    main()
