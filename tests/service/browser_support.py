"""Debian's headless Chromium driven by Playwright (no ``playwright install``).

When ``/usr/bin/chromium`` is missing it is installed once with apt-get (as root);
otherwise the browser tests skip.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]

_install_tried = False


def chromium() -> Path | None:
    """Debian's Chromium, installed once (quietly, as root) when it is missing."""
    global _install_tried
    if CHROMIUM.exists():
        return CHROMIUM
    if _install_tried or not hasattr(os, "geteuid") or os.geteuid() != 0 \
            or shutil.which("apt-get") is None:
        return None
    _install_tried = True
    subprocess.run(
        "apt-get update -qq && apt-get install -y -qq --no-install-recommends chromium",
        shell=True, env={**os.environ, "DEBIAN_FRONTEND": "noninteractive"},
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=900, check=False,
    )
    return CHROMIUM if CHROMIUM.exists() else None


@contextmanager
def launched_chromium() -> Iterator[Any]:
    """A running headless Chromium (a Playwright ``Browser``), or the test skips."""
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    path = chromium()
    if path is None:
        pytest.skip(f"no Chromium at {CHROMIUM}; install Debian's package "
                    "(apt-get install chromium) to run the browser tests")
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(path), args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()
