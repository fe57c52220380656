"""The standard segment joining two poses (seed §2).

:func:`fit_segment` solves the two position conditions for the segment's free
parameters ``(b, L)`` (the heading condition fixes ``a``: :meth:`.Segment.with_turn`)
with a root finder from a few starts near ``L ≈ chord``; where every start fails it
falls back on the seed's evolutionary search (:func:`.evolved_fit.evolve_segment`).
It lives apart from :mod:`.dynamics` because the evolutionary search builds its
segments there too: the curve model is below both ways of fitting it.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import fsolve

from engine.curves.dynamics import Pose, Segment, wrap_angle
from engine.curves.evolved_fit import evolve_segment
from engine.errors import GeometryError

__all__ = ["fit_segment"]


def fit_segment(
    start: Pose, end: Pose, *, turn: float | None = None, tol: float = 1e-10,
    evolve: bool = True,
) -> Segment:
    """Grow the segment that leaves ``start`` and arrives at ``end`` (point, heading, κ).

    Args:
        start, end: the two poses; their curvatures are the segment's end curvatures.
        turn: total heading change; by default ``end.heading − start.heading``
            wrapped into (−π, π] (pass it for turns of π or more).
        tol: largest accepted position residual.
        evolve: when every Newton start fails, search by CMA-ES
            (:func:`~.evolved_fit.evolve_segment`, the seed's evolutionary fit).

    Returns:
        The :class:`Segment`; its end point and heading match ``end`` to ``tol``.

    Raises:
        GeometryError: when no segment with positive length meets the conditions.
    """
    if turn is None:
        turn = wrap_angle(end.heading - start.heading)
    target = end.point - start.point
    chord = float(np.hypot(*target))
    if chord == 0.0:
        raise GeometryError("a standard segment needs distinct end points")
    scale = 1.0 / chord  # solve in units of the chord for conditioning

    def resid(v: np.ndarray) -> np.ndarray:
        b, length = float(v[0]), float(v[1]) * chord
        if length <= 0.0:
            return np.array([1e3, 1e3]) * (1.0 - v[1])
        seg = Segment.with_turn(start, end.kappa, turn, b, length)
        return (seg.displacement() - target) * scale

    best: tuple[float, np.ndarray] | None = None
    for l0 in (1.0, 1.1, 1.3, 1.02, 1.6, 2.0):
        for b0 in (0.0, 10.0, -10.0, 40.0, -40.0):
            sol, _, _ier, _ = fsolve(resid, np.array([b0, l0]), full_output=True, xtol=1e-14)
            r = float(np.max(np.abs(resid(sol)))) * chord
            if sol[1] > 0 and (best is None or r < best[0]):
                best = (r, sol)
            if best is not None and best[0] < tol * 1e-2:
                break
        if best is not None and best[0] < tol * 1e-2:
            break
    if (best is None or best[0] > tol) and evolve:
        return evolve_segment(start, end, turn=turn, tol=tol)
    if best is None or best[0] > tol:
        raise GeometryError(
            f"no standard segment joins {start} to {end} (turn {turn:.4f}): "
            f"best residual {best[0] if best else float('nan'):.2e}"
        )
    b, lr = best[1]
    return Segment.with_turn(start, end.kappa, turn, float(b), float(lr) * chord)
