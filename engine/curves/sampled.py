"""The one array convention for curves (docs/DESIGN.md §2, "Units and arrays").

A :class:`SampledCurve` holds, per sample, the arc length ``s`` (N,), the
position ``xy`` (N, 2) float64 in cell units with y up, the unit tangent ``T``
(N, 2), the unit normal ``N = J·T`` (J = rotation by +90°, so N points to the
left of the direction of travel) and the signed curvature ``kappa`` (N,),
positive when the curve turns left (anticlockwise).

Curves are G2 between samples except at the sample indices listed in
``kinks``: a kink is stored as two consecutive samples at the same position
and arc length with different tangents (the deliberate sharp tips of the
pointed corner style). A closed curve does not repeat its first sample at the
end; its total length is ``length``.

A space curve (a guide curve grown by Frenet–Serret or a spline with z) keeps
its third coordinate in the optional ``depth`` (N,); ``xy``, ``s``, ``T`` and
``kappa`` then describe its projection onto the page.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SampledCurve", "rotate_left"]


def rotate_left(v: np.ndarray) -> np.ndarray:
    """J·v: rotate (..., 2) vectors by +90°."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


@dataclass(frozen=True, eq=False)
class SampledCurve:
    """A curve sampled along its arc length. See the module docstring."""

    s: np.ndarray
    xy: np.ndarray
    tangent: np.ndarray
    kappa: np.ndarray
    closed: bool
    length: float
    kinks: tuple[int, ...] = field(default=())
    #: Optional (N,) depth z of a space curve (positive towards the viewer), or None.
    depth: np.ndarray | None = None

    @property
    def normal(self) -> np.ndarray:
        """Unit normals N = J·T, (N, 2)."""
        return rotate_left(self.tangent)

    def __len__(self) -> int:
        return int(self.s.shape[0])

    def point_at(self, s: np.ndarray) -> np.ndarray:
        """Positions at arc lengths ``s`` (wrapped when closed), linearly interpolated."""
        s = np.asarray(s, dtype=np.float64)
        if self.closed:
            s = np.mod(s, self.length)
            grid = np.append(self.s, self.length)
            xy = np.vstack([self.xy, self.xy[:1]])
        else:
            grid, xy = self.s, self.xy
        return np.stack([np.interp(s, grid, xy[:, 0]), np.interp(s, grid, xy[:, 1])], axis=-1)
