"""Kill and resume: SIGKILL the server mid-job, restart it on the same database,
and the job ends exactly where an uninterrupted run ends."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from sqlalchemy import text

from service.settings import sqlite_url
from service.storage.db import Database
from tests.service.jobs_support import (
    ISSUE_SPEC,
    assert_same_result,
    client_of,
    engine_result,
    finished,
    job_server,
    post_job,
    wait_for,
)

SPEC = {**ISSUE_SPEC, "generations": 8, "seed": 7, "name": "resumed"}


def _alive(pid: int) -> bool:
    """Whether the process runs (a zombie nobody reaped has stopped)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "\nState:\tZ" not in status


@pytest.mark.slow(seconds=20)
def test_a_killed_server_resumes_the_job_from_its_checkpoint(tmp_path: Path) -> None:
    db = tmp_path / "celtic.db"
    srv = job_server(tmp_path, db)
    try:
        with client_of(srv) as c:
            job = post_job(c, SPEC)
            at = wait_for(c, job["id"], lambda j: (j["progress"]["generation"] or 0) >= 2)
            srv.kill()
    finally:
        srv.stop()
    assert not finished(at)
    database = Database(sqlite_url(db))

    def row() -> tuple[str, int, int, int]:
        with database.read() as s:
            return s.execute(text(
                "SELECT status, worker_pid, json_extract(checkpoint, '$.generation'), "
                "(SELECT count(*) FROM genotypes WHERE job_id = jobs.id) FROM jobs")).one()

    try:
        status, pid, _, _ = row()
        # The orphaned worker notices its server is gone and stops without writing
        # (a generous deadline: on a loaded machine it may be slow to get there).
        deadline = time.monotonic() + 120
        while _alive(pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _alive(pid), "the job worker outlived its server"
        status, _, checkpoint_gen, kept = row()
        assert status == "running" and 2 <= checkpoint_gen < SPEC["generations"]
        time.sleep(1.0)
        assert row()[2:] == (checkpoint_gen, kept)  # and nobody writes any more
    finally:
        database.dispose()

    again = job_server(tmp_path, db)
    try:
        with client_of(again) as c:
            done = wait_for(c, job["id"], finished)
            assert done["status"] == "succeeded", done["error"]
            assert_same_result(c, done, engine_result(SPEC))
            assert done["timings"]["resumed_from"] == [checkpoint_gen]
            items = c.get("/v1/gallery", params={"job": job["id"], "limit": 100}).json()
            keys = [c.get(f"/v1/designs/{i['id']}").json()["lineage"]["key"]
                    for i in items["data"]]
            assert len(keys) == len(set(keys)) >= kept  # nothing stored twice
    finally:
        again.stop()
