"""The jobs table: accepting, claiming, checkpointing and ending evolution jobs.

Every change a worker makes is *fenced* by its owner token: the ``UPDATE`` only
lands while the job is still ``running`` under that token, so a worker whose
claim was taken away (its server died and a new one re-queued the job) can
never write again. A generation is stored in one transaction: the individuals
it kept that were not stored yet (genotypes of the job's kind, with fitness
and lineage), the engine's checkpoint, the key → id map and the progress.

Jobs are plain dicts of their columns (times naive UTC, as stored).
"""

from __future__ import annotations

import builtins
import hashlib
import uuid
from collections.abc import Callable, Iterable, Sequence
from datetime import timedelta
from typing import Any

from sqlalchemy import func, insert, select, update
from sqlalchemy.exc import IntegrityError

from schemas.canonical import canonical_json
from service.storage.db import Database, rows_changed
from service.storage.models import GenotypeRow, JobRow, TagRow
from service.storage.store import NotFound, decode_cursor, encode_cursor, now

__all__ = [
    "ACTIVE",
    "FINISHED",
    "Abandoned",
    "IdempotencyConflict",
    "JobStore",
    "NotAwaiting",
    "TooManyJobs",
    "individual_name",
    "population_ids",
    "spec_hash",
]

#: Statuses a job never leaves, and those of a job still to run.
FINISHED = ("succeeded", "failed", "cancelled")
ACTIVE = ("queued", "running")


class IdempotencyConflict(Exception):
    """The Idempotency-Key was used before with another spec."""


class TooManyJobs(Exception):
    """As many jobs are queued or running as the limit allows."""

    def __init__(self, limit: int) -> None:
        super().__init__(f"{limit} jobs are already queued or running")
        self.limit = limit


class Abandoned(Exception):
    """Raised inside a write to roll it back: the worker lost its server."""


class NotAwaiting(Exception):
    """The job is not waiting for a choice (or has ended)."""


def spec_hash(spec: dict[str, Any]) -> str:
    """The SHA-256 of a spec's canonical JSON (what an Idempotency-Key is bound to)."""
    return hashlib.sha256(canonical_json(spec).encode("utf-8")).hexdigest()


def individual_name(job_name: str | None, job_id: str, key: str) -> str:
    """``"<job name or id8> g3 #7"`` for the record key ``g3-7``."""
    gen, _, index = key.removeprefix("g").partition("-")
    suffix = f" g{gen} #{index}"
    return (job_name or job_id[:8])[: 200 - len(suffix)] + suffix


def _empty_progress(generations: int) -> dict[str, Any]:
    return {"generation": None, "generations": generations, "evaluations": 0, "best": None,
            "mean": None, "terms": {}, "logbook": []}


def progress_of(state: dict[str, Any], generations: int) -> dict[str, Any]:
    """The progress document of an engine run state."""
    logbook = state["logbook"]
    last = logbook[-1] if logbook else {}
    return {"generation": state["generation"], "generations": generations,
            "evaluations": state["evaluations"], "best": last.get("best"),
            "mean": last.get("mean"), "terms": last.get("terms", {}), "logbook": logbook}


def _ids(keys: Iterable[str], key_ids: dict[str, str]) -> list[str]:
    return [key_ids[k] for k in keys if k in key_ids]


def population_ids(state: dict[str, Any] | None, key_ids: dict[str, str]) -> list[str] | None:
    """A run state's current population as genotype ids (None before generation 0)."""
    return None if state is None else _ids((r["key"] for r in state["population"]), key_ids)


def result_ids(state: dict[str, Any] | None, key_ids: dict[str, str]) -> dict[str, Any] | None:
    """A run state's hall of fame, population and Pareto front as genotype ids."""
    if state is None:
        return None
    front = state.get("pareto_front")
    return {"hall_of_fame": _ids((r["key"] for r in state["hall_of_fame"]), key_ids),
            "population": population_ids(state, key_ids),
            "pareto_front": None if front is None else _ids(front, key_ids)}


def _as_dict(row: JobRow) -> dict[str, Any]:
    return {c.key: getattr(row, c.key) for c in JobRow.__table__.columns}


class JobStore:
    """The jobs of one database."""

    def __init__(self, database: Database) -> None:
        self.db = database

    # -- clients ----------------------------------------------------------------------

    def create(self, *, kind: str, name: str | None, spec: dict[str, Any],
               initial_docs: list[dict[str, Any]], idempotency_key: str | None,
               max_active: int) -> tuple[dict[str, Any], bool]:
        """Queue a job: ``(job, True)``, or ``(the job of that key, False)`` on a retry.

        Raises :class:`IdempotencyConflict` when the key names another spec and
        :class:`TooManyJobs` when ``max_active`` jobs are queued or running.
        """
        digest = spec_hash(spec)
        if idempotency_key is not None:
            earlier = self._by_key(idempotency_key, digest)
            if earlier is not None:
                return earlier, False
        at = now()
        id_ = str(uuid.uuid4())
        try:
            with self.db.write() as s:
                active = s.scalar(select(func.count()).select_from(JobRow).where(
                    JobRow.status.in_(ACTIVE), JobRow.awaiting_choice.is_(False))) or 0
                if active >= max_active:
                    raise TooManyJobs(max_active)
                s.execute(insert(JobRow).values(
                    id=id_, kind=kind, name=name, spec=spec, initial_docs=initial_docs,
                    status="queued", progress=_empty_progress(spec["generations"]),
                    result=None, checkpoint=None, key_ids={}, idempotency_key=idempotency_key,
                    spec_hash=digest, awaiting_choice=False, choice=None,
                    cancel_requested=False, error=None, attempts=0, created_at=at,
                    updated_at=at, timings={}))
                # Read in the same transaction: the answer is the job as accepted
                # (queued), not whatever the runner made of it a moment later.
                row = s.get(JobRow, id_)
                assert row is not None  # inserted in this very transaction
                created = _as_dict(row)
        except IntegrityError:  # a concurrent retry with the same key won the race
            earlier = self._by_key(idempotency_key or "", digest)
            if earlier is None:
                raise
            return earlier, False
        return created, True

    def _by_key(self, key: str, digest: str) -> dict[str, Any] | None:
        with self.db.read() as s:
            row = s.scalars(select(JobRow).where(JobRow.idempotency_key == key)).first()
            if row is None:
                return None
            if row.spec_hash != digest:
                raise IdempotencyConflict(key)
            return _as_dict(row)

    def get(self, id_: str) -> dict[str, Any]:
        """The job, or :class:`~service.storage.store.NotFound`."""
        with self.db.read() as s:
            row = s.get(JobRow, id_)
            if row is None:
                raise NotFound(id_)
            return _as_dict(row)

    def status(self, id_: str) -> dict[str, Any]:
        """What the event stream follows — ``status``, ``awaiting_choice``, ``error``
        and ``progress`` — without the checkpoint and spec; or NotFound."""
        with self.db.read() as s:
            row = s.execute(select(JobRow.status, JobRow.awaiting_choice, JobRow.error,
                                   JobRow.progress).where(JobRow.id == id_)).first()
            if row is None:
                raise NotFound(id_)
            return row._asdict()

    def list(self, *, limit: int, cursor: str | None = None
             ) -> tuple[builtins.list[dict[str, Any]], int, str | None]:
        """One page of jobs, newest first: ``(jobs, count of all jobs, next cursor)``."""
        q = select(JobRow)
        if cursor is not None:
            at, after = decode_cursor(cursor)
            q = q.where((JobRow.created_at < at)
                        | ((JobRow.created_at == at) & (JobRow.id < after)))
        with self.db.read() as s:
            count = s.scalar(select(func.count()).select_from(JobRow)) or 0
            rows = s.scalars(q.order_by(JobRow.created_at.desc(), JobRow.id.desc())
                             .limit(limit + 1)).all()
            jobs = [_as_dict(r) for r in rows[:limit]]
        nxt = encode_cursor(jobs[-1]["created_at"], jobs[-1]["id"]) if len(rows) > limit else None
        return jobs, count, nxt

    def cancel(self, id_: str) -> dict[str, Any]:
        """Ask a job to stop. A queued or waiting job ends at once; a running one
        when its worker next looks (within a generation). Ended jobs: NotAwaiting."""
        with self.db.write() as s:
            row = s.get(JobRow, id_)
            if row is None:
                raise NotFound(id_)
            if row.status in ("succeeded", "failed"):
                raise NotAwaiting(f"the job has already {row.status}")
            if row.status != "cancelled":
                row.cancel_requested = True
                row.updated_at = now()
                if row.status == "queued" or row.awaiting_choice:
                    self._end(row, "cancelled")
            return _as_dict(row)

    def choose(self, id_: str, choice: dict[str, Any]) -> dict[str, Any]:
        """Store the designer's choice (record keys) and queue the next generation."""
        with self.db.write() as s:
            row = s.get(JobRow, id_)
            if row is None:
                raise NotFound(id_)
            if not row.awaiting_choice or row.status != "running":
                raise NotAwaiting("the job is not waiting for a choice")
            row.choice, row.awaiting_choice, row.status = choice, False, "queued"
            row.updated_at = now()
            return _as_dict(row)

    # -- the supervisor -----------------------------------------------------------------

    def claim(self, owner: str, pid: int, host: str, lease_s: float) -> dict[str, Any] | None:
        """Take the oldest queued job for ``owner`` (running, leased), or None."""
        with self.db.write() as s:
            row = s.scalars(select(JobRow).where(
                JobRow.status == "queued", JobRow.awaiting_choice.is_(False))
                .order_by(JobRow.created_at, JobRow.id).limit(1)).first()
            if row is None:
                return None
            at = now()
            row.status, row.owner, row.owner_pid, row.owner_host = "running", owner, pid, host
            row.lease_until = at + timedelta(seconds=lease_s)
            row.attempts += 1
            row.started_at = row.started_at or at
            row.updated_at = at
            return _as_dict(row)

    def requeue_orphans(self, host: str, alive: Callable[[int], bool]) -> builtins.list[str]:
        """Queue again the running jobs whose lease lapsed or whose server (on this
        host) is gone; they resume from their checkpoint."""
        at = now()
        out = []
        with self.db.write() as s:
            for row in s.scalars(select(JobRow).where(
                    JobRow.status == "running", JobRow.awaiting_choice.is_(False))):
                lapsed = row.lease_until is None or row.lease_until < at
                gone = row.owner_host == host and row.owner_pid is not None and not alive(
                    row.owner_pid)
                if lapsed or gone:
                    self._requeue(row)
                    out.append(row.id)
        return out

    def started(self, id_: str, owner: str, worker_pid: int) -> None:
        """Note the worker process running a claimed job."""
        with self.db.write() as s:
            s.execute(update(JobRow).where(JobRow.id == id_, JobRow.owner == owner)
                      .values(worker_pid=worker_pid)
                      .execution_options(synchronize_session=False))

    def release(self, held: Iterable[tuple[str, str]]) -> None:
        """Queue again the ``(job id, owner)`` jobs given up (the server is shutting down)."""
        with self.db.write() as s:
            for id_, owner in held:
                row = s.get(JobRow, id_)
                if row is not None and row.owner == owner and row.status == "running":
                    self._requeue(row)

    @staticmethod
    def _requeue(row: JobRow) -> None:
        row.status, row.owner, row.owner_pid, row.owner_host = "queued", None, None, None
        row.lease_until, row.updated_at = None, now()

    # -- the worker ---------------------------------------------------------------------

    def renew(self, id_: str, owner: str, lease_s: float) -> bool:
        """Extend the lease; False when the job is no longer this owner's."""
        with self.db.write() as s:
            done = s.execute(update(JobRow).where(
                JobRow.id == id_, JobRow.owner == owner, JobRow.status == "running")
                .values(lease_until=now() + timedelta(seconds=lease_s))
                .execution_options(synchronize_session=False))
            return rows_changed(done) == 1

    def cancel_requested(self, id_: str) -> bool:
        with self.db.read() as s:
            return bool(s.scalar(select(JobRow.cancel_requested).where(JobRow.id == id_)))

    def save_generation(self, id_: str, owner: str, state: dict[str, Any],
                        individuals: Sequence[dict[str, Any]], *, generations: int,
                        interactive: bool, timings: dict[str, Any],
                        still_owner: Callable[[], bool] = lambda: True) -> str | None:
        """Store one generation in one transaction; the job's status after it
        (``running``, ``succeeded``, or ``awaiting``), or None when the job is no
        longer this owner's (nothing is written).

        ``individuals`` are the kept records not stored yet: ``{key, genotype,
        generation, parents: [keys], operator, scores, costs, fitness}``.
        """
        with self.db.write() as s:
            row = s.get(JobRow, id_)
            if row is None or row.owner != owner or row.status != "running":
                return None
            key_ids = dict(row.key_ids)
            at = now()
            rows, tags = [], []
            for ind in individuals:
                gid = str(uuid.uuid4())
                key_ids[ind["key"]] = gid
                lineage = {"key": ind["key"], "operator": ind["operator"],
                           "parents": [key_ids[p] for p in ind["parents"] if p in key_ids],
                           "scores": ind["scores"], "costs": ind["costs"]}
                rows.append({"id": gid, "kind": row.kind, "genotype": ind["genotype"],
                             "name": individual_name(row.name, row.id, ind["key"]),
                             "created_at": at, "updated_at": at, "version": 1,
                             "builtin": False, "job_id": row.id,
                             "generation": ind["generation"], "fitness": ind["fitness"],
                             "lineage": lineage})
                tags += [{"genotype_id": gid, "tag": t} for t in ("evolved", f"job:{row.id}")]
            if rows:
                s.execute(insert(GenotypeRow), rows)
                s.execute(insert(TagRow), tags)
            row.checkpoint, row.key_ids = state, key_ids
            row.progress = progress_of(state, generations)
            row.timings, row.choice, row.updated_at = timings, None, at
            if state["generation"] >= generations:
                self._end(row, "succeeded")
                outcome = "succeeded"
            elif interactive:
                row.awaiting_choice, row.owner, row.lease_until = True, None, None
                outcome = "awaiting"
            else:
                outcome = "running"
            if not still_owner():  # the server died while this was being written
                raise Abandoned
            return outcome

    def end(self, id_: str, owner: str, status: str, error: str | None = None) -> bool:
        """End a job this owner holds (``cancelled`` or ``failed``)."""
        with self.db.write() as s:
            row = s.get(JobRow, id_)
            if row is None or row.owner != owner or row.status != "running":
                return False
            row.error = error
            self._end(row, status)
            return True

    @staticmethod
    def _end(row: JobRow, status: str) -> None:
        at = now()
        row.status, row.owner, row.lease_until = status, None, None
        row.awaiting_choice = False
        row.finished_at, row.updated_at = at, at
        row.result = result_ids(row.checkpoint, row.key_ids)

