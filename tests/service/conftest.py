"""Fixtures for the service: a real ``celtic serve`` subprocess on a free port; the
command line run as a subprocess; problem documents checked."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

GRID = {"grid": {"width": 3, "height": 2}}
PROBLEM = "application/problem+json"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


#: The render time limit of test servers. The service's 10 s is a production guard; on a
#: busy machine running the suite in parallel, a gallery picture at 720 px can take
#: longer, and a test of the picture is not a test of the limit. Tests of the limit
#: set their own (test_fuzz: 1 s).
TEST_RENDER_TIMEOUT_S = "120"
#: Render processes of a test server (the service's default is one per core). Tests that
#: need more set their own (test_gallery_page: 2); with xdist running a server per
#: worker beside the tests, one per core each would only start processes (~1.5 CPU s
#: each) that wait.
TEST_RENDER_WORKERS = "1"
#: Warm spares of a test server: none (the service's default is one). The tests of
#: isolation after a timeout set their own.
TEST_WORKER_SPARES = "0"
#: How long a test client waits for an answer: beyond the render limit above, so a slow
#: render is the server's 504 (or its picture), never the client giving up first.
CLIENT_TIMEOUT_S = 150.0


class Server:
    """``python -m service.cli serve`` on a free port, its output kept in a log file."""

    def __init__(self, workdir: Path, db: Path | str, env: dict[str, str] | None = None) -> None:
        self.workdir = workdir
        self.db = db
        self.env = {"CELTIC_RENDER_TIMEOUT_S": TEST_RENDER_TIMEOUT_S,
                    "CELTIC_RENDER_WORKERS": TEST_RENDER_WORKERS,
                    "CELTIC_WORKER_SPARES": TEST_WORKER_SPARES, **os.environ,
                    "CELTIC_DATA_DIR": str(workdir / "data"), **(env or {})}
        self.log = workdir / "server.log"
        self.proc: subprocess.Popen[bytes] | None = None
        self.url = ""

    def start(self, timeout: float = 180.0) -> Server:
        """Start and wait for ``/healthz``: a generous deadline, since a start on a loaded
        machine (imports, migrations, render workers) takes many times a quiet one's
        few seconds, and the wait ends as soon as the server answers."""
        for _ in range(3):
            if self._start(timeout):
                return self
        raise RuntimeError(f"celtic serve found no free port:\n{self.output()}")

    def _start(self, timeout: float) -> bool:
        """One attempt; False when the port was taken between free_port() and the bind
        (another xdist worker's server got it first)."""
        port = free_port()
        self.url = f"http://127.0.0.1:{port}"
        logged = self.log.stat().st_size if self.log.exists() else 0
        with self.log.open("ab") as log:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "service.cli", "serve", "--port", str(port),
                 "--db", str(self.db)],
                cwd=self.workdir, env=self.env, stdout=log, stderr=subprocess.STDOUT,
            )
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                if "address already in use" in self.output()[logged:].lower():
                    return False
                raise RuntimeError(f"celtic serve exited {self.proc.returncode}:\n{self.output()}")
            try:
                if httpx.get(f"{self.url}/healthz", timeout=5).status_code == 200:
                    return True
            except httpx.TransportError:
                pass
            time.sleep(0.1)
        self.stop()
        raise RuntimeError(f"celtic serve did not answer /healthz:\n{self.output()}")

    def kill(self) -> None:
        """SIGKILL: no shutdown, no flushing."""
        assert self.proc is not None
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=10)

    def stop(self) -> None:
        if self.proc is None or self.proc.poll() is not None:
            return
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.kill()

    def output(self) -> str:
        return self.log.read_text(errors="replace") if self.log.exists() else ""


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """One server for the HTTP tests that do not need their own."""
    workdir = tmp_path_factory.mktemp("serve")
    srv = Server(workdir, workdir / "celtic.db").start()
    try:
        yield srv
    finally:
        srv.stop()
    assert "database is locked" not in srv.output()
    assert "Traceback" not in srv.output(), srv.output()


@pytest.fixture
def client(server: Server) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=server.url, timeout=CLIENT_TIMEOUT_S) as c:
        yield c


def celtic(*args: str, cwd: Path | None = None, stdin: str | None = None
           ) -> subprocess.CompletedProcess[str]:
    """``python -m service.cli ARGS...``, its output captured as text."""
    return subprocess.run([sys.executable, "-m", "service.cli", *args], cwd=cwd, input=stdin,
                          capture_output=True, text=True, timeout=120)


def problem(r: httpx.Response, status: int) -> dict:
    """The RFC 9457 problem document of an answer that must have ``status``."""
    assert r.status_code == status, r.text
    assert r.headers["content-type"] == PROBLEM
    body = r.json()
    assert body["status"] == status and body["title"] and body["detail"] and body["type"]
    return body


def create(client: httpx.Client, name: str = "knot", tags: list[str] | None = None,
           genotype: dict | None = None) -> httpx.Response:
    r = client.post("/v1/designs", json={"name": name, "tags": tags or [],
                                         "genotype": genotype or GRID})
    assert r.status_code == 201, r.text
    return r
