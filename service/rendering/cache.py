"""A content-addressed cache of rendered pictures: memory LRU plus an optional disk tier.

Keys are SHA-256 digests of everything that determines the output (engine version,
resource kind, canonical genotype JSON, format and size), so an entry never goes
stale while :data:`ENGINE_VERSION` is honest: bump :data:`RENDER_REVISION` whenever
the engine's drawing changes without a package version bump.

The memory tier is bounded by the total size of the cached bytes; the disk tier by the
total size of its files. Disk entries are written to a temporary file in the same
directory and moved into place with :func:`os.replace`, so a process killed mid-write
never leaves a torn entry (only a stray temporary file, removed at the next start).
Disk eviction removes the least recently used files; "used" is the file's mtime,
refreshed on every disk hit, so the order survives restarts.

The cache is thread-safe: FastAPI runs sync endpoints in a thread pool.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import threading
from collections import OrderedDict
from importlib import metadata
from pathlib import Path
from typing import Any

from schemas.canonical import canonical_json

__all__ = ["ENGINE_VERSION", "RENDER_REVISION", "RenderCache"]

#: Bump when rendering output changes without a package version change.
RENDER_REVISION = 1


def _package_version() -> str:
    try:
        return metadata.version("celtic-canvas")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "0+unknown"


#: Part of every cache key: a new engine never serves an old engine's pictures.
ENGINE_VERSION = f"{_package_version()}+r{RENDER_REVISION}"

_SUFFIX = ".bin"
_TMP_PREFIX = ".tmp-"


class RenderCache:
    """Thread-safe LRU of rendered bytes, bounded by total size.

    Args:
        max_bytes: bound on the total size of the entries kept in memory.
        directory: if given, entries are also written there and read back on a
            memory miss (including by a later process).
        disk_max_bytes: bound on the total size of the files in ``directory``
            (defaults to ``max_bytes``).

    An entry bigger than a tier's bound is not stored in that tier.
    """

    def __init__(
        self,
        max_bytes: int,
        directory: Path | None = None,
        *,
        disk_max_bytes: int | None = None,
    ) -> None:
        if max_bytes < 0:
            raise ValueError(f"max_bytes must be ≥ 0, got {max_bytes}")
        self.max_bytes = max_bytes
        self.directory = Path(directory) if directory is not None else None
        self.disk_max_bytes = max_bytes if disk_max_bytes is None else disk_max_bytes
        self._lock = threading.Lock()
        self._mem: OrderedDict[str, bytes] = OrderedDict()  # oldest first
        self._mem_bytes = 0
        self._hits = 0
        self._misses = 0
        self._disk_hits = 0
        # Disk index, least recently used first: key -> file size.
        self._disk: OrderedDict[str, int] = OrderedDict()
        self._disk_bytes = 0
        if self.directory is not None:
            self.directory.mkdir(parents=True, exist_ok=True)
            self._scan_disk()

    # -- keys -------------------------------------------------------------------

    @staticmethod
    def key_for(kind: str, genotype_json: str, fmt: str, size: int | None) -> str:
        """The cache key of a render: SHA-256 hex of a canonical JSON description.

        The genotype is canonicalised (keys sorted, no whitespace), so documents that
        differ only in key order or spacing share a key. Raises ``ValueError`` if
        ``genotype_json`` is not JSON.
        """
        payload = [ENGINE_VERSION, kind, json.loads(genotype_json), fmt, size]
        return hashlib.sha256(canonical_json(payload).encode("utf-8")).hexdigest()

    # -- access -----------------------------------------------------------------

    def get(self, key: str) -> bytes | None:
        """The cached bytes for ``key``, or ``None``; a hit becomes the most recent."""
        with self._lock:
            data = self._mem.get(key)
            if data is not None:
                self._mem.move_to_end(key)
                self._hits += 1
                return data
            on_disk = key in self._disk
        data = self._read_disk(key) if on_disk else None
        with self._lock:
            if data is None:
                self._misses += 1
                return None
            self._hits += 1
            self._disk_hits += 1
            if key in self._disk:
                self._disk.move_to_end(key)
            self._put_memory(key, data)
        return data

    def put(self, key: str, data: bytes) -> None:
        """Store ``data`` under ``key`` in memory and, if configured, on disk."""
        data = bytes(data)
        with self._lock:
            self._put_memory(key, data)
        if self.directory is not None and len(data) <= self.disk_max_bytes:
            self._write_disk(key, data)

    def stats(self) -> dict[str, Any]:
        """Counters: ``hits``, ``misses``, ``bytes`` and ``entries`` in memory, and the
        disk tier's ``disk_hits``, ``disk_bytes`` and ``disk_entries``."""
        with self._lock:
            return {
                "hits": self._hits,
                "misses": self._misses,
                "bytes": self._mem_bytes,
                "entries": len(self._mem),
                "disk_hits": self._disk_hits,
                "disk_bytes": self._disk_bytes,
                "disk_entries": len(self._disk),
            }

    def clear(self) -> None:
        """Drop every entry from memory (the disk tier is kept)."""
        with self._lock:
            self._mem.clear()
            self._mem_bytes = 0

    # -- memory tier (call with the lock held) ------------------------------------

    def _put_memory(self, key: str, data: bytes) -> None:
        old = self._mem.pop(key, None)
        if old is not None:
            self._mem_bytes -= len(old)
        if len(data) > self.max_bytes:
            return
        self._mem[key] = data
        self._mem_bytes += len(data)
        while self._mem_bytes > self.max_bytes:
            _, evicted = self._mem.popitem(last=False)
            self._mem_bytes -= len(evicted)

    # -- disk tier ----------------------------------------------------------------

    def _path(self, key: str) -> Path:
        assert self.directory is not None
        if not key or not all(c in "0123456789abcdef" for c in key):
            raise ValueError(f"cache keys are lowercase hex digests, got {key!r}")
        return self.directory / f"{key}{_SUFFIX}"

    def _scan_disk(self) -> None:
        assert self.directory is not None
        found: list[tuple[float, str, int]] = []
        for entry in os.scandir(self.directory):
            if not entry.is_file():
                continue
            if entry.name.startswith(_TMP_PREFIX):  # left by a killed writer
                _unlink(Path(entry.path))
                continue
            if not entry.name.endswith(_SUFFIX):
                continue
            st = entry.stat()
            found.append((st.st_mtime, entry.name[: -len(_SUFFIX)], st.st_size))
        found.sort()
        with self._lock:
            for _, key, size in found:
                self._disk[key] = size
                self._disk_bytes += size
            victims = self._evict_disk_locked()
        for key in victims:
            _unlink(self._path(key))

    def _read_disk(self, key: str) -> bytes | None:
        path = self._path(key)
        try:
            data = path.read_bytes()
        except FileNotFoundError:  # evicted meanwhile, perhaps by another process
            with self._lock:
                size = self._disk.pop(key, None)
                if size is not None:
                    self._disk_bytes -= size
            return None
        try:
            os.utime(path)  # most recently used, for eviction after a restart too
        except OSError:
            pass
        return data

    def _write_disk(self, key: str, data: bytes) -> None:
        path = self._path(key)
        assert self.directory is not None
        fd, tmp = tempfile.mkstemp(prefix=_TMP_PREFIX, dir=self.directory)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, path)
        except BaseException:
            _unlink(Path(tmp))
            raise
        with self._lock:
            old = self._disk.pop(key, None)
            if old is not None:
                self._disk_bytes -= old
            self._disk[key] = len(data)
            self._disk_bytes += len(data)
            victims = self._evict_disk_locked()
        for victim in victims:
            _unlink(self._path(victim))

    def _evict_disk_locked(self) -> list[str]:
        victims = []
        while self._disk_bytes > self.disk_max_bytes and self._disk:
            key, size = self._disk.popitem(last=False)
            self._disk_bytes -= size
            victims.append(key)
        return victims


def _unlink(path: Path) -> None:
    try:
        path.unlink()
    except FileNotFoundError:
        pass
