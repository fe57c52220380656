"""Lines of line art as distance functions along a symmetry (seed §3).

A :class:`Line` is a distance function d(s): samples ``d_i`` at arc-length
positions ``s_i`` along a symmetry (skeleton), flagged *exterior* (the
outermost outline, which occludes) or *interior*. An open line is a stroke over
``[s[0], s[-1]]`` with strictly increasing ``s`` and is evaluated with a
shape-preserving cubic (PCHIP), so it never overshoots its samples; a closed
line (an eye) is a loop of ``(s, d)`` points evaluated with a periodic cubic
spline over its chord length.

**Corners.** A line drawn with a sharp turn (the apex of a V) lists the samples
where it turns in ``corners``. The interpolant is broken there: each run of
samples between two corners (or an end) is interpolated on its own — PCHIP for
an open line, a not-a-knot cubic over the chord length for the arcs of a closed
one — so the line stays smooth between its corners and keeps its angle at them
(a run of two samples is straight). A line without corners is interpolated as a
whole, as before.

Stored as ``{"s": [...], "d": [...], "exterior": bool}`` (plus ``"closed"``,
``"name"`` and ``"corners"`` when set), the JSON of
:class:`schemas.sleeve.DistanceLine`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline, PchipInterpolator, PPoly

from engine.errors import CelticError, GeometryError

__all__ = [
    "ElementError",
    "Line",
    "line_from_dict",
    "line_to_dict",
    "overlap_groups",
]


class ElementError(CelticError):
    """A sleeve or form genotype that is not well formed (names the field and the rule)."""


Span = tuple[float, float, int]


def overlap_groups(spans: Iterable[Span], tol: float) -> list[list[Span]]:
    """``(a, b, i)`` arc-length ranges, sorted, grouped where they overlap: a range joins
    the group before it when it starts within ``tol`` of that group's furthest end."""
    groups: list[list[Span]] = []
    for a, b, i in sorted(spans):
        if groups and a <= max(g[1] for g in groups[-1]) + tol:
            groups[-1].append((a, b, i))
        else:
            groups.append([(a, b, i)])
    return groups


def _open_interpolant(s: np.ndarray, d: np.ndarray, corners: tuple[int, ...]) -> PPoly:
    """d(s): PCHIP over each run of samples between corners, joined into one piecewise
    polynomial (the runs share their corner sample, so the breakpoints are ``s``)."""
    if not corners:
        return PchipInterpolator(s, d, extrapolate=False)
    cuts = [0, *corners, s.shape[0] - 1]
    runs = [PchipInterpolator(s[a:b + 1], d[a:b + 1]) for a, b in pairwise(cuts)]
    return PPoly(np.hstack([r.c for r in runs]), s, extrapolate=False)


def _closed_interpolant(pts: np.ndarray, corners: tuple[int, ...]
                        ) -> tuple[Any, float, np.ndarray]:
    """A loop of points (n, 2) as ``(fn, total, t_corners)``: ``fn(t)`` the point at chord
    length ``t ∈ [0, total)`` from the first corner (from the first point when there is
    none); periodic cubic without corners, a not-a-knot cubic over each arc between
    corners with them."""
    if corners:
        pts = np.roll(pts, -corners[0], axis=0)
        corners = tuple(c - corners[0] for c in corners)
    loop = np.vstack([pts, pts[:1]])
    t = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(loop, axis=0).T))])
    if t[-1] <= 0.0 or np.any(np.diff(t) <= 0.0):
        raise GeometryError("a closed line has repeated consecutive points")
    if not corners:
        return CubicSpline(t, loop, bc_type="periodic", axis=0), float(t[-1]), np.zeros(0)
    cuts = [*corners, pts.shape[0]]
    arcs = [CubicSpline(t[a:b + 1], loop[a:b + 1], axis=0) for a, b in pairwise(cuts)]
    fn = PPoly(np.concatenate([a.c for a in arcs], axis=1), t, extrapolate="periodic")
    return fn, float(t[-1]), t[list(corners)]


@dataclass(frozen=True, eq=False)
class Line:
    """One line: samples ``s`` (n,), ``d`` (n,), the exterior flag, closed, name, and the
    indices of its ``corners`` (module docstring)."""

    s: np.ndarray
    d: np.ndarray
    exterior: bool = False
    closed: bool = False
    name: str | None = None
    corners: tuple[int, ...] = ()
    _fn: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        s = np.asarray(self.s, dtype=np.float64)
        d = np.asarray(self.d, dtype=np.float64)
        if s.ndim != 1 or s.shape != d.shape or s.shape[0] < 2:
            raise GeometryError("a line needs matching 1-d arrays s and d of at least 2 samples")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(d))):
            raise GeometryError("a line's samples must be finite")
        if self.closed:
            if s.shape[0] < 3:
                raise GeometryError("a closed line needs at least 3 points")
        elif np.any(np.diff(s) <= 0.0):
            raise GeometryError("s must be strictly increasing along an open line")
        corners = tuple(int(c) for c in self.corners)
        lo, hi = (0, s.shape[0] - 1) if self.closed else (1, s.shape[0] - 2)
        if any(b <= a for a, b in pairwise(corners)) or (
                corners and not lo <= corners[0] <= corners[-1] <= hi):
            raise GeometryError(f"corners must be increasing sample indices in {lo} … {hi}")
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "d", d)
        object.__setattr__(self, "corners", corners)
        if self.closed:
            pts = np.column_stack([s, d])
            if np.allclose(pts[0], pts[-1]):  # the last point is the first again
                pts = pts[:-1]
                corners = tuple(sorted({c % pts.shape[0] for c in corners}))
            object.__setattr__(self, "_fn", _closed_interpolant(pts, corners))
        else:
            object.__setattr__(self, "_fn", _open_interpolant(s, d, corners))

    @property
    def s_range(self) -> tuple[float, float]:
        """``(s_a, s_b)``: the part of the symmetry the line covers."""
        return float(self.s.min()), float(self.s.max())

    def __call__(self, s: np.ndarray | float) -> np.ndarray:
        """d(s) of an open line (NaN outside ``[s_a, s_b]``)."""
        if self.closed:
            raise GeometryError("a closed line is not a function of s; use points()")
        return self._fn(np.asarray(s, dtype=np.float64))

    def points(self, spacing: float = 0.01) -> np.ndarray:
        """Dense ``(s, d)`` samples (m, 2), at most ``spacing`` apart in the (s, d) plane.

        An open line is sampled evenly along its arc length in (s, d); every point
        lies exactly on the PCHIP d(s), so steep parts get as many samples as
        flat ones. A closed line does not repeat its first point.
        """
        if not spacing > 0.0:
            raise GeometryError(f"spacing must be positive, got {spacing}")
        if self.closed:
            fn, total, at_corners = self._fn
            n = max(8, int(np.ceil(total / spacing)))
            t = np.linspace(0.0, total, n, endpoint=False)
            if at_corners.size:  # every corner is a sample, so it stays sharp
                t = np.unique(np.concatenate([t, at_corners]))
            return fn(t)
        # Arc length of the interpolant itself, from a fine pass between the knots,
        # then points evenly spaced along it.
        fine = np.unique(np.concatenate([
            np.linspace(a, b, 16, endpoint=False) for a, b in zip(self.s[:-1], self.s[1:],
                                                                   strict=True)
        ] + [self.s[-1:]]))
        fd = self._fn(fine)
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(fine), np.diff(fd)))])
        n = max(2, int(np.ceil(arc[-1] / spacing * 1.05)) + 1)
        s = np.interp(np.linspace(0.0, arc[-1], n), arc, fine)
        s[0], s[-1] = self.s[0], self.s[-1]
        s = np.unique(np.concatenate([s, self.s]))  # keep the knots (corners, tips)
        return np.column_stack([s, self._fn(s)])


def line_from_dict(doc: Mapping[str, Any]) -> Line:
    """A :class:`Line` from its JSON genotype ``{"s", "d", "exterior"[, "closed", "name"]}``."""
    return Line(
        np.asarray(doc["s"], dtype=np.float64),
        np.asarray(doc["d"], dtype=np.float64),
        bool(doc.get("exterior", False)),
        bool(doc.get("closed", False)),
        doc.get("name"),
        tuple(doc.get("corners") or ()),
    )


def line_to_dict(line: Line, decimals: int = 5) -> dict[str, Any]:
    """The JSON genotype of ``line`` (numbers rounded to ``decimals``)."""
    out: dict[str, Any] = {
        "s": [round(float(v), decimals) for v in line.s],
        "d": [round(float(v), decimals) for v in line.d],
        "exterior": bool(line.exterior),
    }
    if line.closed:
        out["closed"] = True
    if line.name:
        out["name"] = line.name
    if line.corners:
        out["corners"] = list(line.corners)
    return out
