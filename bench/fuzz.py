"""Fuzzing the live service with schemathesis, every phase of it, and counting.

Schemathesis' engine (the one behind ``st run``) runs its four phases against a
running server — *examples* (the schema's own examples), *coverage* (boundary
and invalid values of every parameter, deterministic), *fuzzing* (hypothesis,
``max_examples`` per operation) and *stateful* (chains linked through the
``Location`` of a ``201`` and the ids in answers) — with the default checks
that fit this API: response schema, status code, content type and response
headers conformance, rejection of invalid data, use after delete, availability
after create, unsupported methods. Every answer passes through
:func:`tally_and_judge`, which counts it and stands in for schemathesis'
``not_a_server_error``: a 5xx fails unless it is one of the limits the API
documents (:func:`documented_limit`).

The run is derandomized (hypothesis' ``derandomize``, a fixed seed), so CI sends
the same requests every time and a failure there can be reproduced;
``CELTIC_FUZZ_RANDOM=1`` draws a new seed instead (printed; ``--seed`` replays it).
Findings already reported are in :data:`KNOWN`: listed apart, not failing.

    python bench/fuzz.py                       # the full run on a server of its own
    python bench/fuzz.py --max-examples 10 --phases fuzzing,stateful
    python bench/fuzz.py --url http://127.0.0.1:8000   # a running server (loopback)

It prints a status-code histogram per operation, the case count by phase, and
every failure with a ``curl`` line that reproduces it; it exits 1 on a new
failure, an engine error (a request that hung past 30 s is one) or a traceback
in the server's log. ``tests/service/test_fuzz.py`` runs :data:`QUICK` in the
normal suite and :data:`FULL` with ``--run-long``.
"""

from __future__ import annotations

import argparse
import os
import random
import re
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # run as a script: import bench.* from the repository root,
    # and not this directory's service.py as the `service` package
    sys.path[0] = str(Path(__file__).resolve().parents[1])

import httpx
import schemathesis
from schemathesis.engine import events, from_schema

from bench.server import check_loopback, running_server, server_log

__all__ = ["FULL", "KNOWN", "PHASES", "QUICK", "SERVER_ENV", "FuzzRun", "documented_limit",
           "explore_seed", "fuzz", "seed_data"]

PHASES = ("examples", "coverage", "fuzzing", "stateful")
#: The seed of the derandomized runs (any fixed number does).
SEED = 20240611
#: The fuzz server's render limit: short, so that the renders the limits allow to
#: time out (grids up to 200 × 200, PNGs up to 4096 px) end quickly.
SERVER_ENV = {
    "CELTIC_RENDER_TIMEOUT_S": "1",
    # Evolution jobs the fuzzer submits run beside it on a 2-core machine: one at a
    # time, serially, so that they do not starve the requests being checked.
    "CELTIC_MAX_JOBS": "1",
    "CELTIC_JOB_MAP": "serial",
}
#: schemathesis' checks that stand. Left out: ``not_a_server_error`` (replaced by
#: ``tally_and_judge``), ``positive_data_acceptance`` (schema-valid is not
#: buildable: a break on a site the grid does not have is a 422 by design), the
#: auth checks (there is no auth) and ``max_response_time`` (a 2-core CI machine).
CHECKS = (
    "tally_and_judge",
    "status_code_conformance",
    "content_type_conformance",
    "response_schema_conformance",
    "response_headers_conformance",
    "negative_data_rejection",
    "use_after_free",
    "ensure_resource_availability",
    "missing_required_header",
    "unsupported_method",
)
#: The budgets of the two standing runs (tests/service/test_fuzz.py). QUICK: every
#: phase, the coverage phase on the designs collection only (the whole of it is
#: ~12,000 cases); about a minute. FULL: every phase on every operation, ≥ 2,000
#: cases (~14,000); minutes.
QUICK = {"max_examples": 4, "max_steps": 5, "coverage_paths": r"^/v1/designs$"}
FULL = {"max_examples": 30, "max_steps": 10, "coverage_paths": None}
#: The seed job: small enough to finish in seconds on one core.
JOB = {"kind": "designs", "population": 4, "generations": 2, "seed": 1,
       "init": {"grid": {"width": 3, "height": 3}}, "fitness": {"single_cord": 1.0}}
RENDER_BUSY = "/problems/render-busy"
RENDER_TIMEOUT = "/problems/render-timeout"


def _is_render(path: str) -> bool:
    return path.endswith((".svg", ".png")) or path == "/v1/render"


def _uses_a_worker(method: str, path: str) -> bool:
    """Whether the operation runs a task on the worker pool (and may wait for one)."""
    return (_is_render(path) or path.endswith("/info") or path == "/v1/forms/import-svg"
            or (method in ("POST", "PUT", "PATCH") and path.startswith("/v1/")
                and not path.endswith(("/cancel", "/choice"))))


def documented_limit(method: str, path: str, status: int, headers: Any, body: Any) -> str | None:
    """The limit a 5xx answer is, when the API documents it; ``None`` for a server error.

    ``path`` is the operation's template (``/v1/designs/{id}/info``), ``body`` the
    parsed JSON answer. Explicit and narrow, from the README's limits:

    * 504 ``render-timeout``: a render (``render.svg``, ``render.png``,
      ``thumbnail.png``, ``POST /v1/render``), a knot summary (``…/info``) or an
      SVG import — grids up to 200 × 200 and PNGs up to 4096 px are valid and may
      take minutes; and the checks of the kinds whose building is bounded by the
      time limit rather than by size: compositions (every element's crossings
      solved together) and guide curves (the cord of a 200 × 200 design), on
      ``POST``, ``PUT`` and ``PATCH``. A design's, sleeve's or form's check is
      bounded by size (a 200 × 200 design: 0.1 s): its 504 is a finding;
    * 503 ``render-busy`` with ``Retry-After``: an operation that runs in a worker
      (a render, ``/info``, an import, a write's check, a job's layout) while every
      worker is busy.
      (A ``render-worker`` 503 — a worker that died — is a finding.)
    """
    kind = body.get("type") if isinstance(body, dict) else None
    if status == 503 and kind == RENDER_BUSY and _uses_a_worker(method, path) and (
        "retry-after" in headers
    ):
        return "worker slots busy"
    if status == 504 and kind == RENDER_TIMEOUT:
        if _is_render(path) or path.endswith("/info") or path == "/v1/forms/import-svg":
            return "render time limit"
        if path.startswith(("/v1/compositions", "/v1/guide-curves")) and method in (
            "POST", "PUT", "PATCH"
        ):
            return "check time limit"
    return None


@dataclass(frozen=True)
class Known:
    """A finding reported and not fixed yet: a failure of ``check`` on an operation
    matching ``operation`` (a regular expression over ``METHOD /path``) whose
    title or message contains ``message``. Delete the entry once its fix lands."""

    check: str
    operation: str
    message: str
    why: str

    def matches(self, failure: Failure) -> bool:
        return (failure.check == self.check
                and self.message in f"{failure.title}\n{failure.message}"
                and re.fullmatch(self.operation, failure.operation) is not None)


_WRITES = r"(POST /v1/[a-z-]+|(PUT|PATCH) /v1/[a-z-]+/\{id\})"

#: Findings of this fuzzer reported to the service's owners, listed apart by a run
#: and not failing it, each as narrow as the finding. Timing-dependent ones (504s)
#: show up on a loaded machine only.
KNOWN = (
    Known("negative_data_rejection", _WRITES + r"|POST /v1/render", "Incorrect type",
          "pydantic's lax mode coerces JSON types the schema forbids: "
          '"flip": 0 or "yes" → true, "width": "8" or true → a number'),
    Known("unsupported_method", r"[A-Z]+ /v1/forms/import-svg",
          "Wrong response to undeclared method",
          "/v1/forms/{id} also matches /v1/forms/import-svg: other methods answer "
          "that route's 415 (not JSON) or 422 (not a UUID), not 405"),
    Known("negative_data_rejection", r"GET /v1/[a-z-]+", "/properties/tag (was array, became",
          "schemathesis' own false positive: its invalid `tag` (an integer, 1) is sent "
          "as tag=1, which is the valid array [\"1\"] on the wire"),
    Known("response_schema_conformance", r"GET /v1/jobs/\{id\}/events",
          "SSE event violates schema",
          "the stream is described as one string (OpenAPI 3.1 has no itemSchema); "
          "schemathesis checks each event ({id, event, data}) against that schema"),
)

@dataclass
class Failure:
    check: str
    operation: str
    title: str
    message: str
    curl: str

    def __str__(self) -> str:
        return f"{self.operation}: [{self.check}] {self.title}\n  {self.message}\n  {self.curl}"

    @property
    def known(self) -> Known | None:
        return next((k for k in KNOWN if k.matches(self)), None)


@dataclass
class FuzzRun:
    """What one run sent and found."""

    seed: int
    by_phase: Counter[str] = field(default_factory=Counter)
    statuses: Counter[int] = field(default_factory=Counter)
    by_operation: dict[str, Counter[int]] = field(default_factory=dict)
    limits: Counter[str] = field(default_factory=Counter)  # documented 5xx seen, by reason
    failures: list[Failure] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)  # engine errors: timeouts, crashes
    phase_s: dict[str, float] = field(default_factory=dict)  # wall time of each phase
    running_time: float = 0.0
    stop_reason: str = ""

    @property
    def cases(self) -> int:
        return sum(self.by_phase.values())

    def record(self, case: schemathesis.Case, response: schemathesis.Response) -> str | None:
        phase = case.meta.phase.name.value if case.meta is not None else "explicit"
        label = f"{case.method} {case.operation.path}"
        self.by_phase[phase] += 1
        self.statuses[response.status_code] += 1
        self.by_operation.setdefault(label, Counter())[response.status_code] += 1
        if response.status_code < 500:
            return None
        try:
            body = response.json()
        except ValueError:
            body = None
        reason = documented_limit(case.method, case.operation.path, response.status_code,
                                  response.headers, body)
        if reason is not None:
            self.limits[f"{response.status_code} {reason}"] += 1
        return reason

    @property
    def new_failures(self) -> list[Failure]:
        return [f for f in self.failures if f.known is None]

    @property
    def undocumented_5xx(self) -> int:
        """Server errors that are not a documented limit."""
        return sum(n for s, n in self.statuses.items() if s >= 500) - sum(self.limits.values())

    def summary(self) -> str:
        lines = [
            f"seed {self.seed}: {self.cases} cases in {self.running_time:.0f} s "
            f"({', '.join(f'{p} {n}' for p, n in self.by_phase.items())}; "
            f"{', '.join(f'{p} {t:.0f} s' for p, t in self.phase_s.items() if p in self.by_phase)}"
            f"); "
            f"stopped: {self.stop_reason}",
            "statuses: " + ", ".join(f"{s} × {n}" for s, n in sorted(self.statuses.items())),
        ]
        if self.limits:
            lines.append("documented limits: "
                         + ", ".join(f"{k} × {n}" for k, n in sorted(self.limits.items())))
        lines.append(f"{len(self.new_failures)} failures, "
                     f"{len(self.failures) - len(self.new_failures)} known, "
                     f"{len(self.errors)} errors")
        return "\n".join(lines)

    def report(self) -> str:
        """The summary, then every failure and error in full."""
        parts = [self.summary()]
        parts += [f"FAIL {f}" for f in self.new_failures]
        parts += [f"KNOWN ({f.known.why}) {f}" for f in self.failures if f.known]
        parts += [f"ERROR {e}" for e in self.errors]
        return "\n\n".join(parts)

    def histogram(self) -> str:
        width = max(map(len, self.by_operation), default=10)
        return "\n".join(
            f"{label:<{width}}  " + "  ".join(f"{s}×{n}" for s, n in sorted(c.items()))
            for label, c in sorted(self.by_operation.items())
        )


_current: FuzzRun | None = None
_lock = threading.Lock()


@schemathesis.check
def tally_and_judge(ctx: Any, response: schemathesis.Response, case: schemathesis.Case) -> None:
    """Counts every answer; a 5xx fails unless :func:`documented_limit` names it."""
    run = _current
    if run is None:  # a schemathesis run that is not ours
        return None
    with _lock:
        reason = run.record(case, response)
    if response.status_code >= 500 and reason is None:
        raise AssertionError(
            f"server error {response.status_code}: {response.text[:300]}"
        )
    return None


def _config(url: str, *, seed: int, max_examples: int, phases: Iterable[str],
            max_steps: int, deterministic: bool,
            coverage_paths: str | None = None) -> schemathesis.Config:
    phases = set(phases)
    unknown = phases - set(PHASES)
    if unknown:
        raise ValueError(f"unknown phases {sorted(unknown)}; schemathesis has {PHASES}")
    return schemathesis.Config.from_dict({
        "seed": seed,
        # No cache of earlier runs' answers: each run sends what its seed says.
        "cache": {"enabled": False},
        "base-url": url,
        "workers": 1,
        # A request that hangs fails as a network error after this long; renders are
        # cut at the server's 1 s limit, so 30 s is far past anything honest.
        "request-timeout": 30,
        # Server-sent events: a job's stream ends with the job; read a few events only.
        "max-stream-events": 3,
        "generation": {"max-examples": max_examples, "deterministic": deterministic,
                       "database": "none"},
        "phases": {
            "examples": {"enabled": "examples" in phases},
            "coverage": {"enabled": "coverage" in phases},
            "fuzzing": {"enabled": "fuzzing" in phases},
            "stateful": {"enabled": "stateful" in phases, "max-steps": max_steps},
        },
        "checks": {"enabled": False, **{name: {"enabled": True} for name in CHECKS}},
        # The coverage phase's cases for the other operations' paths are left out.
        **({"operations": [{"exclude-path-regex": coverage_paths,
                            "phases": {"coverage": {"enabled": False}}}]}
           if coverage_paths else {}),
    })


def _failures(event: events.ScenarioFinished, url: str) -> Iterable[Failure]:
    recorder = event.recorder
    for case_id, checks in recorder.checks.items():
        for node in checks:
            if node.failure_info is None:
                continue
            case = recorder.cases[case_id].value
            failure = node.failure_info.failure
            yield Failure(check=node.name, operation=f"{case.method} {case.operation.path}",
                          title=failure.title, message=failure.message.strip()[:500],
                          curl=case.as_curl_command(base_url=url))


def fuzz(url: str, *, seed: int | None = None, max_examples: int = 25,
         phases: Iterable[str] = PHASES, max_steps: int = 10, max_time: int | None = None,
         coverage_paths: str | None = None) -> FuzzRun:
    """One schemathesis run of ``phases`` against the server at ``url`` (loopback).

    ``seed=None`` is the derandomized run that CI repeats; a number is that seed's
    run (:func:`explore_seed` draws one). ``max_examples`` bounds the fuzzing
    phase per operation, ``max_steps`` a stateful scenario, ``max_time`` the run
    (seconds); ``coverage_paths``, a regular expression, limits the coverage phase
    (deterministic, but ~200 cases an operation) to the operations of those paths.
    """
    global _current
    check_loopback(url)
    config = _config(url, seed=SEED if seed is None else seed, max_examples=max_examples,
                     phases=phases, max_steps=max_steps, deterministic=seed is None,
                     coverage_paths=coverage_paths)
    if max_time is not None:
        config.max_time = max_time
    schema = schemathesis.openapi.from_url(f"{url}/openapi.json", config=config)
    run = FuzzRun(seed=config.seed)
    seen: set[tuple[str, str, str]] = set()
    _current = run
    started: dict[str, float] = {}
    try:
        for event in from_schema(schema).execute():
            if isinstance(event, events.PhaseStarted):
                started[event.phase.name.value] = event.timestamp
            elif isinstance(event, events.PhaseFinished) and event.phase.name.value in PHASES \
                    and event.phase.name.value in started:
                name = event.phase.name.value
                run.phase_s[name] = run.phase_s.get(name, 0.0) + event.timestamp - started[name]
            elif isinstance(event, events.ScenarioFinished):
                for failure in _failures(event, url):
                    key = (failure.check, failure.operation, failure.title)
                    if key not in seen:  # shrinking repeats a failure; keep the first
                        seen.add(key)
                        run.failures.append(failure)
            elif isinstance(event, events.NonFatalError):
                run.errors.append(f"{event.label}: {event.info}")
            elif isinstance(event, events.FatalError):
                run.errors.append(f"fatal: {event.exception!r}")
            elif isinstance(event, events.EngineFinished):
                run.running_time = event.running_time
                run.stop_reason = str(event.stop_reason)
    finally:
        _current = None
    return run


def seed_data(url: str) -> None:
    """A stored design and a small finished evolution job, so that the job and
    gallery operations reach more than their 404s: schemathesis takes the ids it
    sees in answers (``GET /v1/jobs``, ``GET /v1/gallery``) into later requests."""
    with httpx.Client(base_url=url, timeout=60) as http:
        def post(path: str, body: dict[str, Any]) -> httpx.Response:
            # The fuzz server's one-second limit is for huge inputs; on a machine busy
            # enough to overrun it with a small one, the documented answer is to retry.
            for _ in range(10):
                r = http.post(path, json=body)
                if r.status_code not in (503, 504):
                    break
                time.sleep(1)
            r.raise_for_status()
            return r

        post("/v1/designs", {"name": "seed", "tags": ["fuzz"],
                             "genotype": {"grid": {"width": 3, "height": 2}}})
        r = post("/v1/jobs", JOB)
        job = r.headers["location"]
        deadline = time.monotonic() + 120
        while http.get(job).json()["status"] not in ("succeeded", "failed", "cancelled"):
            if time.monotonic() > deadline:
                raise RuntimeError(f"the seed job {job} did not finish in 120 s")
            time.sleep(0.5)


def explore_seed() -> int | None:
    """``None`` (the derandomized run), or a new seed when ``CELTIC_FUZZ_RANDOM=1``."""
    if os.environ.get("CELTIC_FUZZ_RANDOM") == "1":
        return random.randrange(1 << 32)
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-examples", type=int, default=FULL["max_examples"],
                        help=f"fuzzing-phase cases per operation ({FULL['max_examples']})")
    parser.add_argument("--max-steps", type=int, default=FULL["max_steps"],
                        help=f"steps per stateful scenario ({FULL['max_steps']})")
    parser.add_argument("--phases", default=",".join(PHASES),
                        help=f"comma-separated, of {','.join(PHASES)} (all)")
    parser.add_argument("--seed", type=int, default=None,
                        help="a seed to replay (default: the derandomized run; "
                             "CELTIC_FUZZ_RANDOM=1 draws a new one)")
    parser.add_argument("--max-time", type=int, default=None,
                        help="spend this many seconds: the fuzzing and stateful phases "
                             "then go on drawing new cases until the time is up")
    parser.add_argument("--url", help="fuzz this running server instead of starting one "
                                      "(loopback; give it CELTIC_RENDER_TIMEOUT_S=1)")
    args = parser.parse_args()
    seed = args.seed if args.seed is not None else explore_seed()
    kwargs = dict(seed=seed, max_examples=args.max_examples, max_steps=args.max_steps,
                  phases=[p.strip() for p in args.phases.split(",") if p.strip()],
                  max_time=args.max_time)
    log = ""
    if args.url:
        url = check_loopback(args.url)
        seed_data(url)
        run = fuzz(url, **kwargs)
    else:
        with tempfile.TemporaryDirectory(prefix="celtic-fuzz-") as tmp:
            with running_server(Path(tmp), SERVER_ENV) as url:
                print(f"fuzzing {url} ...", file=sys.stderr, flush=True)
                seed_data(url)
                run = fuzz(url, **kwargs)
            log = server_log(Path(tmp))
    print(run.histogram())
    print()
    print(run.report())
    crashed = "Traceback" in log
    if crashed:
        print("\nthe server logged a traceback:\n" + log[log.index("Traceback"):][:4000])
    sys.exit(1 if run.new_failures or run.errors or crashed else 0)


if __name__ == "__main__":
    main()
