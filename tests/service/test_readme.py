"""The README's first Quick start command works as a newcomer runs it.

It runs in a fresh copy of the project with a fresh virtual environment, so it
installs the project from its own files. ``celtic serve`` is given a free port
(the command's default, 8000, may be taken on a shared machine); the test waits
for ``/healthz`` and stops the server.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import httpx
import pytest

from tests.service.conftest import free_port

ROOT = Path(__file__).resolve().parents[2]


def quick_start_lines() -> list[str]:
    text = (ROOT / "README.md").read_text()
    section = text.split("## Quick start", 1)[1]
    block = section.split("```", 2)[1]
    return [line for line in block.splitlines() if line.strip()]


def test_quick_start_has_exactly_two_commands() -> None:
    lines = quick_start_lines()
    assert len(lines) == 2
    assert lines[0].rstrip().endswith("celtic serve")
    assert "pytest" in lines[1]


@pytest.mark.slow(seconds=45)
def test_first_command_installs_and_serves(tmp_path: Path) -> None:
    files = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    ).stdout.split()
    copy = tmp_path / "celtic-canvas"
    for name in files:
        if (ROOT / name).is_file():
            (copy / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, copy / name)
    port = free_port()
    command = re.sub(r"celtic serve$", f"celtic serve --port {port}", quick_start_lines()[0])
    env = {k: v for k, v in os.environ.items() if not k.startswith(("VIRTUAL_ENV", "CELTIC_"))}
    # The same command, minus pip's byte-compiling of every module it installs (numpy,
    # scipy, dask, …: compileall takes ~25 CPU s over the test venv's site-packages)
    # and its version check: the modules the server imports compile as it imports
    # them, and nothing else is run. (PIP_COMPILE=0, not PIP_NO_COMPILE=1: pip reads
    # the latter as "compile", pip 23.2 checked.)
    env |= {"PIP_COMPILE": "0", "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    proc = subprocess.Popen(
        ["bash", "-c", command], cwd=copy, env=env, start_new_session=True,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                pytest.fail(f"the command exited {proc.returncode}:\n{proc.stdout.read()[-3000:]}")
            try:
                answer = httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=2)
                if answer.status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            time.sleep(1)
        else:
            pytest.fail("the service did not answer /healthz within 10 minutes")
        assert answer.json()["database"] == "ok"
        assert (copy / "data" / "celtic.db").exists()  # the embedded default
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
