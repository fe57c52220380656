"""Curvature terms of sampled curves (seed §2: the standard segments minimise
bending; docs/DESIGN.md §5).

All take :class:`~engine.curves.sampled.SampledCurve` s and integrate with the
trapezoid rule over the samples; deliberate kinks (pointed tips) split a
curve into smooth pieces and are not integrated across.

* ``bending_energy`` — ∫κ² ds / L (1 / cell²): a circle of radius r gives 1/r².
* ``smoothness`` — ∫(dκ/ds)² ds / L (1 / cell⁴): 0 for a circle or a line; for
  κ = a·s it is a².
* ``min_radius_cost`` — how far the tightest radius 1/max|κ| falls below half
  the band width (where the inner edge would fold), in half widths:
  max(0, 1 − r_min / (w/2)).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise

import numpy as np

from engine.curves.sampled import SampledCurve

__all__ = ["bending_energy", "curvature_cost", "min_radius_cost", "smoothness"]


def _pieces(curve: SampledCurve) -> list[tuple[np.ndarray, np.ndarray]]:
    """(s, κ) of each smooth piece; a closed curve's last interval wraps to its start."""
    s, k = curve.s, curve.kappa
    if curve.closed and len(s) > 1:
        s = np.append(s, curve.length)
        k = np.append(k, k[0])
    cuts = [0, *[i + 1 for i in curve.kinks], len(s)]
    return [(s[a:b], k[a:b]) for a, b in pairwise(cuts) if b - a >= 2]


def _integral(curves: Sequence[SampledCurve], f) -> float:
    total = length = 0.0
    for c in curves:
        for s, k in _pieces(c):
            total += float(np.trapezoid(f(s, k), s))
        length += c.length
    return total / length if length > 0 else 0.0


def bending_energy(curves: Sequence[SampledCurve]) -> float:
    """∫κ² ds over all curves, divided by their total length."""
    return _integral(curves, lambda s, k: k * k)


def smoothness(curves: Sequence[SampledCurve]) -> float:
    """∫(dκ/ds)² ds over all curves, divided by their total length."""

    def f(s: np.ndarray, k: np.ndarray) -> np.ndarray:
        ds = np.diff(s)
        ok = ds > 1e-12
        dk = np.zeros_like(s)
        mid = np.where(ok, np.diff(k) / np.where(ok, ds, 1.0), 0.0)
        # Node values: the mean of the two neighbouring interval slopes.
        dk[1:-1] = 0.5 * (mid[1:] + mid[:-1])
        dk[0], dk[-1] = mid[0], mid[-1]
        return dk * dk

    return _integral(curves, f)


def min_radius_cost(curves: Sequence[SampledCurve], band_width: float) -> float:
    """max(0, 1 − r_min / (w/2)) over all curves (0 while no inner edge folds)."""
    kmax = max((float(np.max(np.abs(c.kappa))) for c in curves if len(c)), default=0.0)
    if kmax == 0.0:
        return 0.0
    return max(0.0, 1.0 - (1.0 / kmax) / (0.5 * band_width))


#: Reference values the composite term divides by: the cords of a plain grid at the
#: default style (standard segments only) measure about these (0.77 and 6.4 on 6 × 6).
BENDING_REFERENCE = 0.8
SMOOTHNESS_REFERENCE = 6.4


def curvature_cost(curves: Sequence[SampledCurve], band_width: float) -> dict[str, float]:
    """The three curvature terms and their composite ``curvature``:
    (E / E_ref + S / S_ref) / 2 + 10 · radius cost (a folding edge outweighs the rest),
    so a plain grid's cords cost about 1."""
    e = bending_energy(curves)
    s = smoothness(curves)
    r = min_radius_cost(curves, band_width)
    return {
        "bending_energy": e,
        "smoothness": s,
        "min_radius": r,
        "curvature": 0.5 * (e / BENDING_REFERENCE + s / SMOOTHNESS_REFERENCE) + 10.0 * r,
    }
