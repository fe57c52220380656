"""SIGKILL the server while clients write: every acknowledged write survives."""

from __future__ import annotations

import sqlite3
import threading
import time
from pathlib import Path

import httpx
import pytest

from tests.service.conftest import GRID, Server

WRITERS = 4


@pytest.mark.slow(seconds=12)
def test_acknowledged_writes_survive_sigkill(tmp_path: Path) -> None:
    db = tmp_path / "durable.db"
    srv = Server(tmp_path, db).start()
    acked: list[str] = []
    errors: list[str] = []
    stop = threading.Event()
    lock = threading.Lock()

    def writer(n: int) -> None:
        # A slow answer is not a lost one: a short timeout would end a writer on a busy
        # machine (a timeout is a TransportError) and leave too few writes to test.
        with httpx.Client(base_url=srv.url, timeout=60) as c:
            i = 0
            while not stop.is_set():
                i += 1
                try:
                    r = c.post("/v1/designs", json={"name": f"w{n}-{i}", "tags": [f"w{n}"],
                                                    "genotype": GRID})
                except httpx.TransportError:
                    return  # the server is gone: this write was never acknowledged
                if r.status_code == 201:
                    with lock:
                        acked.append(r.json()["id"])
                else:
                    errors.append(r.text)

    threads = [threading.Thread(target=writer, args=(n,)) for n in range(WRITERS)]
    for t in threads:
        t.start()
    # Kill at 150 acknowledged writes, or after 20 s with at least 20 (a busy machine),
    # or after 120 s whatever the count: many writes in flight either way.
    start = time.monotonic()
    while len(acked) < 150 and time.monotonic() - start < 120:
        if len(acked) >= 20 and time.monotonic() - start > 20:
            break
        time.sleep(0.05)
    srv.kill()
    stop.set()
    for t in threads:
        t.join(timeout=10)
    assert not errors, errors[:3]
    assert len(acked) >= 20, "the writers barely got going"

    con = sqlite3.connect(db)
    try:
        assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    finally:
        con.close()

    srv.start()
    try:
        with httpx.Client(base_url=srv.url, timeout=10) as c:
            missing = [i for i in acked if c.get(f"/v1/designs/{i}").status_code != 200]
            total = c.get("/v1/designs", params={"limit": 1}).json()["count"]
        assert not missing, f"{len(missing)} of {len(acked)} acknowledged writes lost"
        assert total >= len(acked)
    finally:
        srv.stop()
    con = sqlite3.connect(db)
    try:
        assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    finally:
        con.close()
    assert "database is locked" not in srv.output()
    print(f"{len(acked)} acknowledged writes, all present after SIGKILL")
