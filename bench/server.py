"""``celtic serve`` as a subprocess on a free loopback port, for the benchmarks.

Shared by ``bench/service.py`` (load) and ``bench/fuzz.py`` (schemathesis): the
server gets its own database and data directory under ``workdir`` and is
stopped on exit, whatever happens. Only the loopback address is ever used.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
STARTUP_S = 90.0
LOOPBACK = ("127.0.0.1", "localhost", "::1")


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def check_loopback(url: str) -> str:
    """``url`` unchanged if it names this machine; the benchmarks load nothing else."""
    host = httpx.URL(url).host
    if host not in LOOPBACK:
        raise SystemExit(f"--url must be a loopback address, got {host}")
    return url.rstrip("/")


@contextlib.contextmanager
def running_server(workdir: Path, env: dict[str, str] | None = None) -> Iterator[str]:
    """``celtic serve`` in a subprocess on a free port, with ``env`` added to its
    environment (``CELTIC_*`` settings); yields its base URL, stops it on exit."""
    port = free_port()
    log_path = workdir / "server.log"
    full_env = {**os.environ, "CELTIC_DATA_DIR": str(workdir / "data"), **(env or {})}
    cmd = [sys.executable, "-m", "service.cli", "serve", "--host", "127.0.0.1",
           "--port", str(port), "--db", str(workdir / "bench.db")]
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(cmd, cwd=ROOT, env=full_env, stdout=log,
                                stderr=subprocess.STDOUT)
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


def server_log(workdir: Path) -> str:
    path = workdir / "server.log"
    return path.read_text(errors="replace") if path.exists() else ""
