"""The seed's evolutionary fit of a standard segment (§2: the segments' parameters
found "by evolutionary search on the ranges of their parameters").

:func:`evolve_segment` searches the segment's free parameters ``(b, L)`` with
DEAP's CMA-ES, minimising the position residual at the end pose (the heading
condition is met exactly by ``a``; see :mod:`.dynamics`), then polishes the best
candidate with the root finder. :func:`~.fit.fit_segment` calls it when its
Newton starts all fail — the poses that no closed form or nearby start reaches.

DEAP's CMA-ES draws from the global ``numpy.random``; it is seeded here and
restored afterwards, so the fit is deterministic and leaves no trace.
"""

from __future__ import annotations

import warnings

import numpy as np
from deap import base, cma
from scipy.optimize import fsolve

from engine.curves.dynamics import Pose, Segment
from engine.errors import GeometryError

__all__ = ["evolve_segment"]


class _Cost(base.Fitness):
    """The squared residual, minimised."""

    weights = (-1.0,)


class _Candidate(list):
    """A CMA-ES sample ``[b, L / chord]`` with its fitness (DEAP sorts by it)."""

    def __init__(self, values):
        super().__init__(values)
        self.fitness = _Cost()


def evolve_segment(start: Pose, end: Pose, *, turn: float, tol: float = 1e-10, seed: int = 0,
                   generations: int = 400, population: int = 24) -> Segment:
    """The segment from ``start`` to ``end`` (:class:`~.dynamics.Pose` s) by CMA-ES.

    Args:
        turn: the total heading change (radians).
        tol: largest accepted position residual (cells).
        seed: seed of the search (the global numpy state is restored afterwards).

    Raises:
        GeometryError: when the search ends above ``tol``.
    """
    target = end.point - start.point
    chord = float(np.hypot(*target))
    if chord == 0.0:
        raise GeometryError("a standard segment needs distinct end points")

    def resid(v: np.ndarray) -> np.ndarray:
        b, lr = float(v[0]), float(v[1])
        if lr <= 0.05:
            return np.array([1e3, 1e3]) * (1.1 - lr)
        seg = Segment.with_turn(start, end.kappa, turn, b, lr * chord)
        return (seg.displacement() - target) / chord

    saved = np.random.get_state()  # noqa: NPY002 - DEAP's CMA-ES reads it
    np.random.seed(seed)  # noqa: NPY002
    try:
        strategy = cma.Strategy(centroid=[0.0, 1.2], sigma=1.0, lambda_=population)
        best, best_r = None, np.inf
        for _ in range(generations):
            candidates = strategy.generate(_Candidate)
            scores = [float(np.sum(resid(np.asarray(c)) ** 2)) for c in candidates]
            i = int(np.argmin(scores))
            if scores[i] < best_r:
                best, best_r = np.asarray(candidates[i]), scores[i]
            for c, s in zip(candidates, scores, strict=True):
                c.fitness.values = (s,)
            strategy.update(candidates)
            if best_r < 1e-18:
                break
    finally:
        np.random.set_state(saved)  # noqa: NPY002
    if best is None:  # no candidate had a finite residual
        raise GeometryError(f"no standard segment joins {start} to {end} (turn {turn:.4f}): "
                            "the evolutionary search found no finite residual")
    with warnings.catch_warnings():
        # fsolve warns when it stalls; the residual check below is the judge.
        warnings.simplefilter("ignore", RuntimeWarning)
        polished = fsolve(resid, best, xtol=1e-14)
    r_pol = float(np.max(np.abs(resid(polished)))) * chord
    r_best = float(np.max(np.abs(resid(best)))) * chord
    v, r = (polished, r_pol) if r_pol <= r_best and polished[1] > 0 else (best, r_best)
    if r > tol:
        raise GeometryError(f"no standard segment joins {start} to {end} (turn {turn:.4f}): "
                            f"evolutionary search ended at residual {r:.2e}")
    return Segment.with_turn(start, end.kappa, turn, float(v[0]), float(v[1]) * chord)
