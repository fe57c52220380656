"""A worker process: ``python -m service.rendering.worker_main``, started by
:mod:`service.rendering.pool`.

It reads tasks from standard input and writes replies to the standard output
it was given (:mod:`service.rendering.protocol`: framed JSON, never pickle); the
engine's own prints go to standard error, so they cannot corrupt a reply.

On start it confines itself (:func:`service.lifeline.confine`: killed with its
server, address space capped at ``CELTIC_WORKER_MEMORY_MB``), warms the engine
up, and says it is ready. A reply's ``error`` is one of

``{"kind": "problem", "problem": {status, detail, slug, errors}}``
    bad input, as the problem document the server answers with;
``{"kind": "memory", "limit_mb": m}``
    the task needed more memory than the cap; the worker exits after replying,
    since a process that ran out of memory may be left in any state;
``{"kind": "bug", "message": …}``
    anything else (its traceback goes to standard error).
"""

from __future__ import annotations

import json
import os
import sys
import traceback
from typing import Any, BinaryIO

from service.lifeline import confine, limit_memory
from service.rendering.protocol import encode, read_message

__all__ = ["main"]


def _request_document(args: dict[str, Any]) -> Any:
    """The request document a task's genotype came in, for the problem's pointers."""
    try:
        return {"genotype": json.loads(args["genotype"])}
    except (KeyError, TypeError, ValueError):
        return None


def _out_of_memory_in_cairo(exc: Exception) -> bool:
    # cairo reports a failed allocation as its own error, not as MemoryError.
    return type(exc).__name__ == "CairoError" and "NO_MEMORY" in str(exc)


def _error(exc: Exception, memory_mb: int | None, args: dict[str, Any]) -> dict[str, Any]:
    from service.problem_documents import Refused
    from service.rendering.engine_problems import problem_for

    if isinstance(exc, MemoryError) or _out_of_memory_in_cairo(exc):
        return {"kind": "memory", "limit_mb": memory_mb}
    if isinstance(exc, Refused):
        return {"kind": "problem", "problem": {
            "status": 422, "detail": exc.detail, "slug": "validation", "errors": exc.errors}}
    # A task without a genotype (an SVG import) was refused for its whole body.
    field = "/genotype" if "genotype" in args else ""
    problem = problem_for(exc, ("genotype",), _request_document(args), field)
    if problem is not None:
        return {"kind": "problem", "problem": problem}
    traceback.print_exception(exc, file=sys.stderr)
    return {"kind": "bug", "message": f"{type(exc).__name__}: {exc}"}


def serve(tasks: BinaryIO, replies: BinaryIO, memory_mb: int | None) -> None:
    """Answer tasks until the server closes our input."""
    from service.rendering.tasks import operations

    ops = operations()
    while True:
        message = read_message(tasks)
        if message is None:
            return
        header, payload = message
        op = ops.get(header.get("op", ""))
        try:
            if op is None:
                raise ValueError(f"unknown operation {header.get('op')!r}")
            result, out = op(header.get("args") or {}, payload)
        except Exception as exc:  # every failure becomes a reply
            error = _error(exc, memory_mb, header.get("args") or {})
            del exc  # frees what the failed task held before the reply is built
            replies.write(encode({"ok": False, "error": error}))
            replies.flush()
            if error["kind"] == "memory":
                os._exit(0)
            continue
        replies.write(encode({"ok": True, "result": result}, out))
        replies.flush()


def main() -> None:
    parent = int(os.environ["CELTIC_WORKER_PARENT"])
    memory_mb = int(os.environ.get("CELTIC_WORKER_MEMORY_MB") or 0) or None
    confine(parent)
    # Replies go to the descriptor we were given as stdout; stdout becomes stderr.
    replies = os.fdopen(os.dup(1), "wb", buffering=0)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    tasks = os.fdopen(os.dup(0), "rb", buffering=0)
    from service.rendering.tasks import warm_up

    warm_up()
    limit_memory(memory_mb)
    replies.write(encode({"ready": True, "pid": os.getpid()}))
    serve(tasks, replies, memory_mb)


if __name__ == "__main__":
    main()
