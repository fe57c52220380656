"""The work a worker process does for the server: one function per operation.

Every computation on a client's behalf that can grow with its input — render,
``/info``, the check before a document is stored, SVG import, a job's layout —
is one of these operations, run in a worker process where it can be killed
(:mod:`service.rendering.pool`). Each takes the task's JSON ``args`` and raw
``payload`` and answers ``(result, payload)``: a JSON value and bytes.

Inputs arrive as JSON text and are validated here, in the worker, so nothing
but JSON and bytes crosses the process boundary.

With ``CELTIC_TEST_KINDS=1`` in the worker's environment two test-only
operations exist: ``sleep`` (``{"seconds": s}``) and ``allocate``
(``{"megabytes": m}``, which holds that much memory for a moment).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

from engine.limits import MAX_PNG_SIDE
from service.problem_documents import refused

__all__ = ["FORMATS", "OPERATIONS", "operations"]

FORMATS = ("svg", "png")

Operation = Callable[[dict[str, Any], bytes], tuple[Any, bytes]]


def _kind(args: dict[str, Any]) -> Any:
    from service.kinds import KINDS

    kind = KINDS.get(args.get("kind", ""))
    if kind is None:
        raise refused("/kind", f"unknown kind {args.get('kind')!r}: one of {sorted(KINDS)}")
    return kind


def _genotype(args: dict[str, Any]) -> tuple[Any, Any]:
    kind = _kind(args)
    genotype = kind.schema.model_validate_json(args["genotype"])
    _within_grid_limit(genotype, "/genotype")
    return kind, genotype


def _within_grid_limit(document: Any, at: str) -> None:
    """Refuse a document with a grid beyond the service's limit, before any work."""
    from service.grid_limit import ENV, max_grid_size, oversized_grids

    limit = max_grid_size()
    for pointer, value in oversized_grids(document, limit, at):
        raise refused(pointer, f"a grid of the service is at most {limit} cells on a "
                      f"side ({ENV}), got {value}", limit=limit)


def render(args: dict[str, Any], payload: bytes) -> tuple[None, bytes]:
    """``{kind, genotype, format, size}`` → the SVG (UTF-8) or PNG bytes."""
    fmt, size = args.get("format"), args.get("size")
    if fmt not in FORMATS:
        raise refused("format", f"unknown format {fmt!r}: one of {list(FORMATS)}",
                      where="query")
    if fmt == "png" and (not isinstance(size, int) or isinstance(size, bool)
                         or not 1 <= size <= MAX_PNG_SIDE):
        raise refused("size", f"the longer side in pixels: an integer from 1 to "
                      f"{MAX_PNG_SIDE}, got {size!r}", limit=MAX_PNG_SIDE, where="query")
    kind, genotype = _genotype(args)
    if fmt == "svg":
        return None, kind.render_svg(genotype).encode("utf-8")
    return None, kind.render_png(genotype, size)


def info(args: dict[str, Any], payload: bytes) -> tuple[dict[str, Any], bytes]:
    """``{kind, genotype}`` → the kind's ``/info`` summary."""
    kind, genotype = _genotype(args)
    return kind.info(genotype), b""


def check(args: dict[str, Any], payload: bytes) -> tuple[None, bytes]:
    """``{kind, genotype}`` → nothing, once the engine has built it (else its error)."""
    kind, genotype = _genotype(args)
    kind.check(genotype)
    return None, b""


def import_svg(args: dict[str, Any], payload: bytes) -> tuple[dict[str, Any], bytes]:
    """``{name}`` and the SVG document as payload → the form genotype (JSON)."""
    from engine.elements.svg_import import form_from_svg
    from schemas.form import FormGenotype

    form = form_from_svg(payload, name=args["name"])
    return FormGenotype.model_validate(form).model_dump(mode="json"), b""


def job_layout(args: dict[str, Any], payload: bytes) -> tuple[dict[str, int], bytes]:
    """``{spec, docs}`` → the size of the job's genome, once the spec is admissible."""
    from schemas.evolution import JobSpec
    from service.jobs.admission import fit_layout

    spec = JobSpec.model_validate(args["spec"])
    _within_grid_limit(spec, "")  # the spec is the request's body
    layout = fit_layout(spec, args["docs"])
    return {"genes": len(layout)}, b""


def ping(args: dict[str, Any], payload: bytes) -> tuple[int, bytes]:
    """The worker's pid."""
    return os.getpid(), b""


def _sleep(args: dict[str, Any], payload: bytes) -> tuple[None, bytes]:
    time.sleep(float(args["seconds"]))
    return None, b"slept"


def _allocate(args: dict[str, Any], payload: bytes) -> tuple[int, bytes]:
    import numpy as np

    block = np.ones(int(args["megabytes"]) * 2**20, dtype=np.uint8)
    return int(block.sum() // 2**20), b""


OPERATIONS: dict[str, Operation] = {
    "render": render, "info": info, "check": check, "import_svg": import_svg,
    "job_layout": job_layout, "ping": ping,
}


def operations() -> dict[str, Operation]:
    """The operations of this worker (the test-only ones when ``CELTIC_TEST_KINDS=1``)."""
    if os.environ.get("CELTIC_TEST_KINDS") == "1":
        return {**OPERATIONS, "sleep": _sleep, "allocate": _allocate}
    return OPERATIONS


def warm_up() -> None:
    """Import what every operation needs and render once, so that a task's time limit
    measures its work — not the imports of the first task of its kind — and the first
    render finds the standard segments fitted."""
    import importlib

    for module in ("engine.bands", "engine.composition", "engine.elements.svg_import",
                   "engine.guides", "service.jobs.admission"):
        importlib.import_module(module)
    render({"kind": "designs", "genotype": '{"grid": {"width": 2, "height": 2}}',
            "format": "png", "size": 16}, b"")
