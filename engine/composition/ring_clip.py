"""A form's outline ring cut to an interval of arc length σ along its strand.

Its own module because two stages cut rings: the check before drawing (:mod:`.clashes`,
run by :mod:`.build`: does a form lie on itself?) and the drawing (:mod:`.pieces`, which
takes a built composition). Kept in either, one would import the other's caller.
"""

from __future__ import annotations

import numpy as np

__all__ = ["clip_ring"]


def clip_ring(xy: np.ndarray, sig: np.ndarray, a: float, b: float) -> np.ndarray:
    """A closed ring clipped to ``a ≤ σ ≤ b`` (Sutherland–Hodgman in σ).

    Where the ring leaves the interval and comes back, the exit and re-entry
    points are joined by a straight chord (a flat cut across a body).
    """
    for c, sign in ((a, 1.0), (b, -1.0)):
        if len(xy) == 0:
            break
        f = sign * (sig - c)
        fj = np.roll(f, -1)
        ini, inj = f >= 0, fj >= 0
        cross = ini != inj
        den = np.where(cross, f - fj, 1.0)
        t = np.where(cross, f / den, 0.0)[:, None]
        p_int = xy + t * (np.roll(xy, -1, axis=0) - xy)
        pts = np.stack([xy, p_int], axis=1)
        sg = np.stack([sig, np.full_like(sig, c)], axis=1)
        keep = np.stack([ini, cross], axis=1)
        xy, sig = pts[keep], sg[keep]
    return xy
