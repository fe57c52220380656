"""The wire format between the server and its worker processes: framed JSON, never pickle.

A message is a 4-byte big-endian header length, a UTF-8 JSON object (the
header), then ``header["payload"]`` raw bytes (0 when absent) — a PNG, an SVG
body — so binary data needs no encoding. Both sides refuse a header over
:data:`MAX_HEADER_BYTES` or a payload over :data:`MAX_PAYLOAD_BYTES`: a message
that big is a bug, and reading it would be unbounded.

The worker writes ``{"ready": true, "pid": …}`` once it has warmed up; then
for each task ``{"op": …, "args": {…}}`` it answers one reply, either
``{"ok": true, "result": …}`` or ``{"ok": false, "error": {…}}`` (see
:mod:`service.rendering.worker_main`).
"""

from __future__ import annotations

import json
import struct
from typing import Any, BinaryIO

__all__ = [
    "MAX_HEADER_BYTES",
    "MAX_PAYLOAD_BYTES",
    "ProtocolError",
    "encode",
    "read_message",
    "read_message_async",
]

MAX_HEADER_BYTES = 16 * 2**20
#: Larger than any answer: a 4096 × 4096 RGBA PNG uncompressed is 64 MiB.
MAX_PAYLOAD_BYTES = 256 * 2**20

_LENGTH = struct.Struct(">I")


class ProtocolError(Exception):
    """The other side sent something that is not a message, or went away."""


def encode(header: dict[str, Any], payload: bytes = b"") -> bytes:
    """One message: ``header`` (its ``payload`` length set here) and ``payload``."""
    header = {**header, "payload": len(payload)}
    text = json.dumps(header, separators=(",", ":"), ensure_ascii=False).encode("utf-8")
    if len(text) > MAX_HEADER_BYTES:
        raise ProtocolError(f"header of {len(text)} bytes is over {MAX_HEADER_BYTES}")
    return _LENGTH.pack(len(text)) + text + payload


def _header(raw: bytes) -> dict[str, Any]:
    try:
        header = json.loads(raw)
    except ValueError as exc:
        raise ProtocolError(f"header is not JSON: {exc}") from None
    if not isinstance(header, dict):
        raise ProtocolError("header is not a JSON object")
    size = header.get("payload", 0)
    if not isinstance(size, int) or not 0 <= size <= MAX_PAYLOAD_BYTES:
        raise ProtocolError(f"bad payload length {size!r}")
    return header


def _length(raw: bytes) -> int:
    n = int(_LENGTH.unpack(raw)[0])
    if n > MAX_HEADER_BYTES:
        raise ProtocolError(f"header of {n} bytes is over {MAX_HEADER_BYTES}")
    return n


def _exactly(stream: BinaryIO, n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = stream.read(left)
        if not chunk:
            raise ProtocolError("the stream ended inside a message")
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def read_message(stream: BinaryIO) -> tuple[dict[str, Any], bytes] | None:
    """The next message from a blocking stream; None at a clean end of stream."""
    first = stream.read(_LENGTH.size)
    if not first:
        return None
    if len(first) < _LENGTH.size:
        first += _exactly(stream, _LENGTH.size - len(first))
    header = _header(_exactly(stream, _length(first)))
    return header, _exactly(stream, header["payload"])


async def read_message_async(reader: Any) -> tuple[dict[str, Any], bytes]:
    """The next message from an :class:`asyncio.StreamReader`; ProtocolError at its end."""
    import asyncio

    try:
        n = _length(await reader.readexactly(_LENGTH.size))
        header = _header(await reader.readexactly(n))
        payload = await reader.readexactly(header["payload"]) if header["payload"] else b""
    except asyncio.IncompleteReadError:
        raise ProtocolError("the worker's output ended") from None
    return header, payload
