"""Nothing of ours outlives the server: SIGKILL it ten times and count the processes left.

Its own file so that xdist's per-file scheduling runs it beside the other slow files.
"""

from __future__ import annotations

import time
import uuid
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import pytest

from tests.service.conftest import Server


def _ours(tag: str) -> list[int]:
    """Pids of live processes whose environment carries ``tag`` (children inherit it)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / "environ").read_bytes()
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if tag.encode() in environ and state != "Z":
            found.append(int(entry.name))
    return found


@pytest.mark.slow(seconds=45)
@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs /proc")
def test_nothing_outlives_a_killed_server(tmp_path: Path):
    """SIGKILL ×10, each with render workers, spares and a running job: 5 s later none
    of our processes is left. Two rounds run at a time (each its own data and tag):
    a round mostly waits for processes to start and die."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        left = list(pool.map(lambda r: _kill_round(tmp_path / f"round-{r}", r), range(10)))
    assert left == [[]] * 10


#: The job each fifth round runs while its server is killed.
JOB = {"kind": "designs", "population": 8, "generations": 50, "seed": 1,
       "init": {"grid": {"width": 6, "height": 6}},
       "fitness": {"single_cord": 1.0, "curvature": 1.0}}


def _kill_round(workdir: Path, round_: int) -> list[int]:
    """Start a server (with a job every fifth round), SIGKILL it, and return the pids of
    its processes still alive 5 s later."""
    workdir.mkdir()
    key, value = "CELTIC_TEST_TAG", uuid.uuid4().hex
    tag = f"{key}={value}"
    with_job = round_ % 5 == 0  # a job worker and its evaluation process too
    srv = Server(workdir, workdir / "celtic.db", env={
        key: value, "CELTIC_JOB_PROCESSES": "1", "CELTIC_RENDER_WORKERS": "1",
        "CELTIC_WORKER_SPARES": "1" if with_job else "0"}).start()
    if with_job:
        with httpx.Client(base_url=srv.url, timeout=60) as c:
            assert c.post("/v1/jobs", json=JOB).status_code == 202
        deadline = time.monotonic() + 60
        while len(_ours(tag)) < 5 and time.monotonic() < deadline:
            time.sleep(0.1)
    children = set(_ours(tag)) - {srv.proc.pid}
    # A render worker at least; with a job, its spare, the job worker and its
    # evaluation process too.
    assert len(children) >= (4 if with_job else 1), f"round {round_}: {children}"
    srv.kill()
    deadline = time.monotonic() + 5
    while _ours(tag) and time.monotonic() < deadline:
        time.sleep(0.1)
    return _ours(tag)
