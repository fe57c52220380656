"""Benchmark: the running service under load from locust, at 8 and 32 connections.

Starts ``celtic serve`` on a free loopback port with its own temporary data
directory (render limit ``CELTIC_RENDER_TIMEOUT_S=2``), stores 60 small designs,
then drives it with locust (headless, as a library: one closed-loop user per
connection, no think time) through each scenario in turn, for every connection
count in the same run:

* ``GET /healthz`` — the baseline: routing, JSON, a database ping;
* ``GET /v1/designs/{id}/thumbnail.png`` — a cached render (warmed once first);
* ``GET /v1/designs/{id}`` — a stored document;
* ``GET /v1/designs?limit=50`` — a page of 50 (of 60 stored);
* ``POST /v1/designs`` — a small design stored (checked by the engine first);
* the mix — the five above in equal parts, chosen at random (seeded);
* the mix while one more client POSTs ``/v1/render`` of a 200 × 200 grid at
  4096 px in a loop, each of which runs into the render time limit (504): what
  timed-out renders cost everybody else.

It prints req/s, p50, p99 and the errors by status for each, with the ratio to
the baseline measured at the same connection count in the same run (ratios stay
meaningful on a shared, noisy machine where absolute figures do not). Only the
HTTP API is used, so the figures survive changes to the render pool. Every
scenario is bounded by ``--duration`` seconds and ``--max-requests``; the
server is stopped at the end, whatever happens.

    pip install -e '.[bench]'      # locust
    python bench/service.py [--connections 8,32] [--duration 12] [--max-requests 100000]
    python bench/service.py --url http://127.0.0.1:8000   # a running server (loopback)
"""

from __future__ import annotations

# locust patches the standard library for gevent when it is imported: first, so
# that ssl and sockets are patched before anything else imports them.
try:
    import gevent
    import gevent.event
    from locust import FastHttpUser, constant, task
    from locust.env import Environment
except ImportError:  # pragma: no cover - an explanation, not a feature
    raise SystemExit("bench/service.py needs locust: pip install -e '.[bench]'") from None

import argparse
import itertools
import random
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run as a script: bench.*

import httpx

from bench.server import check_loopback, running_server

SERVER_ENV = {"CELTIC_RENDER_TIMEOUT_S": "2"}
GENOTYPE = {"grid": {"width": 8, "height": 8}}
STORED = 60  # a page of 50 needs at least 50
WARMUP_S = 1.0  # after all users are spawned, before measuring
#: the render that runs into the time limit: the largest grid at the largest size.
HEAVY_RENDER = ("/v1/render?format=png&size=4096",
                {"kind": "designs", "genotype": {"grid": {"width": 200, "height": 200}}})
PRESSURE = "pressure"  # the name of the timing-out client's requests in the stats

Request = Callable[[Any, random.Random], None]  # (locust client, rng) → one request


@dataclass
class Result:
    scenario: str
    connections: int
    latencies: list[float] = field(default_factory=list)  # ms, of 2xx/3xx answers
    statuses: Counter[int] = field(default_factory=Counter)  # 0: no answer
    pressure: Counter[int] = field(default_factory=Counter)  # the timing-out client's, too
    wall_s: float = 0.0

    @property
    def count(self) -> int:
        return len(self.latencies)

    @property
    def rps(self) -> float:
        return self.count / self.wall_s if self.wall_s else 0.0

    @property
    def errors(self) -> Counter[int]:
        return Counter({s: n for s, n in self.statuses.items() if not 200 <= s < 400})

    def percentile(self, q: float) -> float:
        """Nearest-rank percentile, in milliseconds."""
        if not self.latencies:
            return float("nan")
        ordered = sorted(self.latencies)
        rank = max(0, min(len(ordered) - 1, round(q / 100 * len(ordered) + 0.5) - 1))
        return ordered[rank]


class Load(FastHttpUser):
    """One connection sending ``request`` back to back (closed loop, no think time)."""

    wait_time = constant(0)
    network_timeout = connection_timeout = 60.0
    request: Request  # set per scenario
    seeds = itertools.count(1)  # each user its own seeded random stream (the mix)

    def on_start(self) -> None:
        self.rng = random.Random(next(Load.seeds))

    @task
    def one(self) -> None:
        type(self).request(self.client, self.rng)


class TimingOut(FastHttpUser):
    """The one extra client whose every request runs into the render time limit."""

    fixed_count = 1
    wait_time = constant(0)
    network_timeout = connection_timeout = 120.0

    @task
    def heavy(self) -> None:
        path, body = HEAVY_RENDER
        self.client.post(path, json=body, name=PRESSURE)


def run_scenario(url: str, name: str, request: Request, *, connections: int,
                 duration_s: float, max_requests: int, pressure: bool = False) -> Result:
    """Locust with ``connections`` users of ``request`` (and the timing-out client
    when ``pressure``); measured for ``duration_s`` after spawning and a warm-up."""
    result = Result(name, connections)
    measuring = [False]
    enough = gevent.event.Event()

    def on_request(name: str, response_time: float, response: Any = None, **_: Any) -> None:
        if not measuring[0]:
            return
        status = getattr(response, "status_code", 0) or 0
        if name == PRESSURE:
            result.pressure[status] += 1
            return
        result.statuses[status] += 1
        if 200 <= status < 400:  # a fast refusal is no throughput: errors count apart
            result.latencies.append(response_time)
        if sum(result.statuses.values()) >= max_requests:
            enough.set()

    Load.request = staticmethod(request)
    users = [Load, TimingOut] if pressure else [Load]
    env = Environment(user_classes=users, host=url)
    env.events.request.add_listener(on_request)
    runner = env.create_local_runner()
    try:
        total = connections + (1 if pressure else 0)
        runner.start(total, spawn_rate=total)
        deadline = time.monotonic() + 30
        while runner.user_count < total and time.monotonic() < deadline:
            gevent.sleep(0.05)
        gevent.sleep(WARMUP_S)
        measuring[0] = True
        t0 = time.perf_counter()
        enough.wait(timeout=duration_s)
        measuring[0] = False
        result.wall_s = time.perf_counter() - t0
    finally:
        runner.quit()
    return result


def scenarios(design_id: str, salt: int) -> list[tuple[str, Request]]:
    thumb = f"/v1/designs/{design_id}/thumbnail.png"
    doc = f"/v1/designs/{design_id}"

    def healthz(c: Any, rng: random.Random) -> None:
        c.get("/healthz", name="healthz")

    def thumbnail(c: Any, rng: random.Random) -> None:
        c.get(thumb, name="thumbnail")

    def document(c: Any, rng: random.Random) -> None:
        c.get(doc, name="document")

    def page(c: Any, rng: random.Random) -> None:
        c.get("/v1/designs?limit=50", name="list")

    def post(c: Any, rng: random.Random) -> None:
        c.post("/v1/designs", name="post",
               json={"name": f"load {salt} {rng.random():.12f}", "tags": ["load"],
                     "genotype": GENOTYPE})

    single = [
        ("GET /healthz", healthz),
        ("GET /v1/designs/{id}/thumbnail.png", thumbnail),
        ("GET /v1/designs/{id}", document),
        ("GET /v1/designs?limit=50", page),
        ("POST /v1/designs", post),
    ]
    parts = [request for _, request in single]

    def mix(c: Any, rng: random.Random) -> None:
        rng.choice(parts)(c, rng)

    return [*single, ("mix of the five", mix)]


def prepare(url: str) -> str:
    """Store ``STORED`` designs; warm one's thumbnail; return its id."""
    with httpx.Client(base_url=url, timeout=60) as http:
        for i in range(STORED):
            r = http.post("/v1/designs", json={"name": f"bench {i}", "tags": ["bench"],
                                                "genotype": GENOTYPE})
            if r.status_code != 201:
                raise SystemExit(f"POST /v1/designs answered {r.status_code}: {r.text[:500]}")
        design_id = r.json()["id"]
        for path in ("/healthz", f"/v1/designs/{design_id}/thumbnail.png",
                     f"/v1/designs/{design_id}", "/v1/designs?limit=50"):
            r = http.get(path)
            if r.status_code != 200:
                raise SystemExit(f"GET {path} answered {r.status_code}: {r.text[:500]}")
        if len(http.get("/v1/designs?limit=50").json()["data"]) != 50:
            raise SystemExit("GET /v1/designs?limit=50 did not answer 50 designs")
    return design_id


def bench(url: str, args: argparse.Namespace) -> list[Result]:
    design_id = prepare(url)
    plan = scenarios(design_id, random.randrange(1 << 30))
    results = []
    for connections in args.connections:
        runs = [(name, request, False) for name, request in plan]
        runs.append(("mix + 1 client timing out", plan[-1][1], True))
        for name, request, pressure in runs:
            print(f"  {connections} connections: {name} ...", file=sys.stderr, flush=True)
            results.append(run_scenario(url, name, request, connections=connections,
                                        duration_s=args.duration,
                                        max_requests=args.max_requests, pressure=pressure))
    return results


def _statuses(counter: Counter[int]) -> str:
    return " ".join(f"{s or 'none'}×{n}" for s, n in sorted(counter.items())) or "-"


def report(results: list[Result]) -> None:
    print(f"{'conn':>4} {'scenario':<34} {'reqs':>7} {'req/s':>8} {'p50 ms':>8} {'p99 ms':>8}"
          f" {'÷ base':>7} {'p50 × base':>10}  errors")
    for connections in dict.fromkeys(r.connections for r in results):
        group = [r for r in results if r.connections == connections]
        base = group[0]
        for r in group:
            ratio = r.rps / base.rps if base.rps else float("nan")
            p50_ratio = r.percentile(50) / base.percentile(50) if base.latencies else float("nan")
            print(f"{connections:>4} {r.scenario:<34} {r.count:>7} {r.rps:>8.1f}"
                  f" {r.percentile(50):>8.2f} {r.percentile(99):>8.2f}"
                  f" {ratio:>7.3f} {p50_ratio:>10.1f}  {_statuses(r.errors)}")
        for r in group:
            if r.pressure:
                print(f"{'':>4} (the timing-out client, {r.connections} connections: "
                      f"{_statuses(r.pressure)})")
    print("reqs, req/s, p50, p99: 2xx/3xx answers in the measured window; ÷ base: req/s "
          "over the /healthz baseline at the same connections; errors: other answers by "
          "status (none: no answer)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connections", default="8,32",
                        type=lambda s: [int(n) for n in s.split(",")],
                        help="connection counts, comma-separated (8,32)")
    parser.add_argument("--duration", type=float, default=12.0,
                        help="measured seconds per scenario (12)")
    parser.add_argument("--max-requests", type=int, default=100_000,
                        help="at most this many measured requests per scenario (100000)")
    parser.add_argument("--url", help="bench this running server instead of starting one "
                                      "(loopback only; start it with CELTIC_RENDER_TIMEOUT_S=2)")
    args = parser.parse_args()
    t0 = time.monotonic()
    if args.url:
        results = bench(check_loopback(args.url), args)
    else:
        with tempfile.TemporaryDirectory(prefix="celtic-bench-") as tmp, \
                running_server(Path(tmp), SERVER_ENV) as url:
            results = bench(url, args)
    report(results)
    print(f"({time.monotonic() - t0:.0f} s in all)")


if __name__ == "__main__":
    main()
