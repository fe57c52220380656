"""The commands the Docker image runs, run here without Docker (no engine on CI).

The image's ``CMD`` starts the service and its ``HEALTHCHECK`` probes it; both
are read from ``docker/Dockerfile`` itself, given a free port instead of 8000.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.service.conftest import free_port

ROOT = Path(__file__).resolve().parents[2]
DOCKERFILE = (ROOT / "docker" / "Dockerfile").read_text()


def _json_instruction(name: str) -> list[str]:
    """The exec-form ``CMD [...]`` of the last ``name`` instruction (continuations joined)."""
    text = DOCKERFILE.replace("\\\n", " ")
    lines = [line for line in text.splitlines() if re.match(rf"\s*{name}\b", line)]
    return json.loads(lines[-1][lines[-1].index("CMD [") + 4 :])


@pytest.mark.slow(seconds=9)
def test_image_command_serves_and_passes_its_healthcheck(tmp_path: Path) -> None:
    port = str(free_port())
    cmd = [port if arg == "8000" else arg for arg in _json_instruction("CMD")]
    assert cmd[:2] == ["celtic", "serve"] and "0.0.0.0" in cmd
    cmd[0] = shutil.which("celtic") or str(Path(sys.executable).with_name("celtic"))
    env = {**os.environ, "CELTIC_DATA_DIR": str(tmp_path / "data")}
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    probe = _json_instruction("HEALTHCHECK")
    probe = [a.replace("127.0.0.1:8000", f"127.0.0.1:{port}") for a in probe]
    probe[0] = sys.executable
    try:
        # Until the healthcheck passes, within a deadline generous for a loaded machine
        # (the server starts in seconds on a quiet one).
        deadline = time.monotonic() + 180
        while True:
            if proc.poll() is not None:
                raise AssertionError(f"the image command exited:\n{proc.stdout.read()}")
            if subprocess.run(probe, capture_output=True).returncode == 0:
                break
            if time.monotonic() > deadline:
                raise AssertionError("the healthcheck never passed")
            time.sleep(0.5)
        assert (tmp_path / "data" / "celtic.db").exists()  # CELTIC_DATA_DIR is honoured
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)
