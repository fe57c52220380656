"""How a job's generations run, wherever they run: the server's job worker
(:mod:`service.jobs.worker`) and ``celtic evolve`` (:mod:`service.cli.evolve`).
"""

from __future__ import annotations

from typing import Any

from schemas.evolution import JobSpec

__all__ = ["batches_for", "run_context"]


def run_context(spec: JobSpec) -> dict[str, Any]:
    """The evaluation context of a job: fill target and frame."""
    frame = None
    if spec.init.frame is not None:
        frame = [0.0, 0.0, float(spec.init.frame[0]), float(spec.init.frame[1])]
    return {"fill_target": spec.init.fill_target, "frame": frame}


def batches_for(mapper: Any, offspring: int) -> int:
    """How many batches a generation is cut into: a few per worker, so a cancel
    is seen between them, but never below one individual per batch."""
    return max(1, min(offspring, 4 * int(mapper.workers)))
