"""The worker process of one evolution job: resume, step, store, repeat.

The supervisor (:mod:`service.jobs.runner`) spawns :func:`main` with a JSON
config — nothing pickled crosses the boundary. The worker opens its own
database connection and loops: load the checkpoint (or start generation 0),
breed one generation, store it in one transaction, look for a cancel request,
until the job is done, cancelled, or (interactive) waiting for the designer.

It never outlives its server: a watcher thread sees the parent pid change (the
server was SIGKILLed) and exits at once, and every write is fenced by the
worker's owner token and re-checks the parent before committing — so a
restarted server resumes the job from its last checkpoint, exactly.
"""

from __future__ import annotations

import json
import logging
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable
from typing import Any

from schemas.evolution import JobSpec
from service.jobs.execution import batches_for, run_context

__all__ = ["CancellableMap", "Cancelled", "kept_individuals", "main"]

log = logging.getLogger("service.jobs")


class Cancelled(Exception):
    """The job was asked to stop."""


class CancellableMap:
    """An evaluation map that looks for a cancel request between batches.

    The loop cuts a generation into batches; this map hands them to the inner
    map ``workers`` at a time and calls ``check`` before each group, so a cancel
    lands within a fraction of a generation. Results do not depend on batching.
    """

    def __init__(self, inner: Any, check: Callable[[], None]) -> None:
        self.inner, self.check, self.workers = inner, check, inner.workers

    def __call__(self, payloads: list[str]) -> list[str]:
        out: list[str] = []
        for i in range(0, len(payloads), self.workers):
            self.check()
            out += self.inner(payloads[i:i + self.workers])
        return out

    def close(self) -> None:
        self.inner.close()


def kept_individuals(state: dict[str, Any], known: Iterable[str],
                     normalize: Callable[[dict[str, Any]], dict[str, Any]]
                     ) -> list[dict[str, Any]]:
    """The population and hall of fame records of ``state`` not stored yet, as the
    job store wants them (``normalize`` gives the kind's canonical genotype)."""
    seen = set(known)
    out = []
    for rec in [*state["population"], *state["hall_of_fame"]]:
        if rec["key"] in seen:
            continue
        seen.add(rec["key"])
        out.append({"key": rec["key"], "genotype": normalize(rec["doc"]),
                    "generation": rec["generation"], "parents": list(rec["parents"]),
                    "operator": rec["operator"], "scores": rec["scores"],
                    "costs": rec["costs"], "fitness": rec["fitness"]})
    return out


def _die() -> None:
    """Leave now, writing nothing: stop the evaluation processes, then exit."""
    for child in multiprocessing.active_children():
        child.kill()
    os._exit(3)


def _watch(parent: int, interval: float) -> None:
    while True:
        if os.getppid() != parent:
            _die()
        time.sleep(interval)


def _heartbeat(renew: Callable[[], bool], every: float, stop: threading.Event) -> None:
    while not stop.wait(every):
        try:
            if not renew() and not stop.is_set():
                _die()  # the job was taken from us (re-queued by another server)
        except Exception:  # the database is busy: the next beat tries again
            log.warning("lease renewal failed", exc_info=True)


def main(config_text: str) -> None:
    """Run one job (the spawned process's target). ``config_text`` is JSON:
    ``{database_url, job_id, owner, parent_pid, map, processes, dask_scheduler,
    lease_s, heartbeat_s, watch_s, memory_mb}``."""
    cfg = json.loads(config_text)
    parent = int(cfg["parent_pid"])
    if os.getppid() != parent:
        return
    from service.lifeline import confine

    # Killed with the server's supervisor thread even on SIGKILL; memory capped like
    # every worker. (The watcher below also stops the evaluation processes.)
    memory_mb = cfg.get("memory_mb") or None
    confine(parent, memory_mb)
    signal.signal(signal.SIGTERM, lambda *_: _die())
    threading.Thread(target=_watch, args=(parent, cfg.get("watch_s", 0.1)), daemon=True,
                     name="parent-watch").start()

    from engine.evolution import loop
    from engine.evolution.layouts import layout_for
    from engine.evolution.maps import make_map
    from service.jobs.store import Abandoned, JobStore
    from service.kinds import KINDS
    from service.storage.db import Database

    db = Database(cfg["database_url"])
    jobs = JobStore(db)
    job_id, owner = cfg["job_id"], cfg["owner"]
    stop = threading.Event()
    threading.Thread(target=_heartbeat, daemon=True, name="lease", args=(
        lambda: jobs.renew(job_id, owner, cfg["lease_s"]), cfg["heartbeat_s"], stop)).start()
    mapper = None
    try:
        job = jobs.get(job_id)
        spec = JobSpec.model_validate(job["spec"])
        kind = KINDS[spec.kind]
        docs = job["initial_docs"]
        layout = layout_for(kind.engine.name, spec.init, docs[0] if docs else None)

        def check() -> None:
            if jobs.cancel_requested(job_id):
                raise Cancelled

        def normalize(doc: dict[str, Any]) -> dict[str, Any]:
            return kind.schema.model_validate(doc).model_dump(mode="json")

        mapper = CancellableMap(make_map(
            cfg["map"], processes=cfg.get("processes"), dask_scheduler=cfg.get("dask_scheduler"),
            initializer=confine, initargs=(os.getpid(), memory_mb)), check)
        batches = batches_for(mapper, spec.lambda_)
        state, known, choice = job["checkpoint"], set(job["key_ids"]), job["choice"]
        timings = dict(job["timings"] or {})
        if state is not None and not spec.interactive:  # a restart: say where from
            timings["resumed_from"] = [*timings.get("resumed_from", []), state["generation"]]
        while True:
            check()
            t0 = time.perf_counter()
            if state is None:
                state = loop.start(spec, layout, docs, mapper, context=run_context(spec),
                                   batches=batches)
            else:
                state = loop.step(state, spec, layout, mapper, choice=choice, batches=batches)
                choice = None
            t1 = time.perf_counter()
            kept = kept_individuals(state, known, normalize)
            timings = {**timings, **state["timings"],
                       "generation_s": round(t1 - t0, 6),
                       "breeding": timings.get("breeding", 0.0) + (t1 - t0)}
            outcome = jobs.save_generation(
                job_id, owner, state, kept, generations=spec.generations,
                interactive=spec.interactive, timings=timings,
                still_owner=lambda: os.getppid() == parent)
            timings["store"] = timings.get("store", 0.0) + time.perf_counter() - t1
            if outcome is None:
                return  # no longer ours
            known.update(k["key"] for k in kept)
            if outcome != "running":
                return
    except Cancelled:
        stop.set()
        jobs.end(job_id, owner, "cancelled")
    except Abandoned:
        _die()
    except Exception as exc:
        stop.set()
        traceback.print_exc(file=sys.stderr)
        if os.getppid() == parent:
            jobs.end(job_id, owner, "failed", f"{type(exc).__name__}: {exc}"[:2000])
    finally:
        stop.set()
        if mapper is not None:
            mapper.close()
        db.dispose()
