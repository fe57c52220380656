"""Position and Frenet frame of a sampled guide curve at any arc length.

Between samples the position is the cubic Hermite interpolant of the sampled
positions and unit tangents (fourth-order accurate, G1), and the tangent the
normalised linear blend of the two tangents; the normal is N = J·T (left).
A closed curve wraps its arc length; an open one refuses arc lengths outside
``[0, length]`` (with a small tolerance, clamped).
"""

from __future__ import annotations

import numpy as np

from engine.curves.sampled import SampledCurve, rotate_left
from engine.errors import GeometryError

__all__ = ["curve_frame"]

_TOL = 1e-9


def curve_frame(
    curve: SampledCurve, sigma: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(xy, T, N)`` at arc lengths ``sigma`` (m,): each (m, 2)."""
    sigma = np.atleast_1d(np.asarray(sigma, dtype=np.float64))
    s, xy, tan = curve.s, curve.xy, curve.tangent
    if curve.closed:
        sigma = np.mod(sigma - s[0], curve.length) + s[0]
        s = np.append(s, s[0] + curve.length)
        xy = np.vstack([xy, xy[:1]])
        tan = np.vstack([tan, tan[:1]])
    else:
        tol = _TOL * max(1.0, curve.length)
        if sigma.size and (sigma.min() < s[0] - tol or sigma.max() > s[-1] + tol):
            raise GeometryError(
                f"arc length {sigma.min():.6g}..{sigma.max():.6g} lies outside the open "
                f"curve's [{s[0]:.6g}, {s[-1]:.6g}]"
            )
        sigma = np.clip(sigma, s[0], s[-1])
    i = np.clip(np.searchsorted(s, sigma, side="right") - 1, 0, len(s) - 2)
    h = s[i + 1] - s[i]
    safe = np.where(h > 0.0, h, 1.0)
    t = np.where(h > 0.0, (sigma - s[i]) / safe, 0.0)[:, None]
    hh = h[:, None]
    t2, t3 = t * t, t * t * t
    p = ((2 * t3 - 3 * t2 + 1) * xy[i] + (t3 - 2 * t2 + t) * hh * tan[i]
         + (-2 * t3 + 3 * t2) * xy[i + 1] + (t3 - t2) * hh * tan[i + 1])
    tv = (1.0 - t) * tan[i] + t * tan[i + 1]
    norm = np.linalg.norm(tv, axis=1, keepdims=True)
    tv = np.where(norm > 1e-12, tv / np.where(norm > 1e-12, norm, 1.0), tan[i])
    return p, tv, rotate_left(tv)
