"""Plane curves grown from a curvature function (docs/DESIGN.md §4, seed §2).

A standard segment is grown from the curvature polynomial, in the normalised
arc length ``t = s / L ∈ [0, 1]``::

    κ(t) = κ0 (1 − t) + κ1 t + t (1 − t) (a + b (t − ½))

so κ0 and κ1 are the curvatures at the two ends and ``a``, ``b`` shape the
inside. The heading is its exact polynomial integral, ``θ(t) = θ0 + L P(t)``
with ``P(t) = κ0 (t − t²/2) + κ1 t²/2 + a (t²/2 − t³/3) − b t² (1 − t)² / 4``,
and the position is ``x = ∫ cos θ ds``, ``y = ∫ sin θ ds`` by Gauss–Legendre
quadrature (to machine precision: θ is a quartic of modest size).

The heading change fixes ``a`` given ``b`` and ``L`` (:meth:`Segment.with_turn`), so
a segment joining two :class:`Pose` s (point, heading, curvature) has two free
parameters; :func:`engine.curves.fit.fit_segment` finds them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

__all__ = ["Pose", "Segment", "gauss_legendre", "wrap_angle"]

_TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """``a`` wrapped into (−π, π]."""
    w = math.fmod(a + math.pi, _TWO_PI)
    if w <= 0.0:
        w += _TWO_PI
    return w - math.pi


@lru_cache(maxsize=8)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [0, 1] (cached, read-only)."""
    x, w = np.polynomial.legendre.leggauss(n)
    nodes, weights = (x + 1.0) / 2.0, w / 2.0
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


@dataclass(frozen=True)
class Pose:
    """A curve point: position, heading (radians from +x, anticlockwise), signed curvature."""

    x: float
    y: float
    heading: float
    kappa: float = 0.0

    @property
    def point(self) -> np.ndarray:
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class Segment:
    """A curve grown from the curvature polynomial of the module docstring.

    Attributes:
        x0, y0, theta0: start point and heading.
        kappa0, kappa1: curvature at t = 0 and t = 1.
        a, b: interior shape coefficients.
        length: arc length L > 0.
    """

    x0: float
    y0: float
    theta0: float
    kappa0: float
    kappa1: float
    a: float
    b: float
    length: float

    @classmethod
    def with_turn(
        cls, start: Pose, kappa1: float, turn: float, b: float, length: float
    ) -> Segment:
        """The segment leaving ``start`` (its curvature is κ0) with end curvature
        ``kappa1``, shape ``b`` and arc length ``length`` whose heading changes by
        ``turn``: ``a`` solves θ(1) − θ0 = L (κ0 + κ1) / 2 + L a / 6 = turn."""
        a = 6.0 * (turn / length - 0.5 * (start.kappa + kappa1))
        return cls(start.x, start.y, start.heading, start.kappa, kappa1, a, b, length)

    # -- the curvature polynomial -------------------------------------------------
    def kappa(self, t: npt.ArrayLike) -> np.ndarray:
        """κ at normalised arc length(s) t."""
        t = np.asarray(t, dtype=np.float64)
        return (
            self.kappa0 * (1.0 - t)
            + self.kappa1 * t
            + t * (1.0 - t) * (self.a + self.b * (t - 0.5))
        )

    def dkappa_dt(self, t: npt.ArrayLike) -> np.ndarray:
        """dκ/dt (divide by L for dκ/ds)."""
        t = np.asarray(t, dtype=np.float64)
        # d/dt [t(1−t)(a + b(t − ½))] = (1 − 2t)(a + b(t − ½)) + b t (1 − t)
        return (
            self.kappa1
            - self.kappa0
            + (1.0 - 2.0 * t) * (self.a + self.b * (t - 0.5))
            + self.b * t * (1.0 - t)
        )

    def theta(self, t: npt.ArrayLike) -> np.ndarray:
        """Heading at t: the exact integral of κ."""
        t = np.asarray(t, dtype=np.float64)
        p = (
            self.kappa0 * (t - 0.5 * t * t)
            + 0.5 * self.kappa1 * t * t
            + self.a * (0.5 * t * t - t**3 / 3.0)
            - 0.25 * self.b * (t * (1.0 - t)) ** 2
        )
        return self.theta0 + self.length * p

    # -- integrals -----------------------------------------------------------------
    def displacement(self, nodes: int = 40) -> np.ndarray:
        """End point minus start point, by Gauss–Legendre quadrature."""
        g, w = gauss_legendre(nodes)
        th = self.theta(g)
        return self.length * np.array([w @ np.cos(th), w @ np.sin(th)])

    @property
    def end(self) -> Pose:
        d = self.displacement()
        return Pose(
            float(self.x0 + d[0]), float(self.y0 + d[1]), float(self.theta(1.0)), self.kappa1
        )

    @property
    def start(self) -> Pose:
        return Pose(self.x0, self.y0, self.theta0, self.kappa0)

    @property
    def turn(self) -> float:
        """Total heading change θ(1) − θ0 (not wrapped)."""
        return float(self.theta(1.0) - self.theta0)

    def smoothness(self) -> float:
        """∫ (dκ/ds)² ds = (1/L) ∫₀¹ (dκ/dt)² dt, exact (a quartic integrand)."""
        g, w = gauss_legendre(4)
        return float(w @ self.dkappa_dt(g) ** 2) / self.length

    def bending_energy(self) -> float:
        """∫ κ² ds, exact (a sextic integrand)."""
        g, w = gauss_legendre(5)
        return float(w @ self.kappa(g) ** 2) * self.length

    def max_abs_kappa(self) -> float:
        """max |κ| over [0, 1], exactly: at the ends or where dκ/dt (a quadratic) vanishes."""
        # dκ/dt = c0 + c1 t + c2 t² — collect the coefficients by sampling three points.
        ts = np.array([0.0, 0.5, 1.0])
        c2, c1, c0 = np.polyfit(ts, self.dkappa_dt(ts), 2)
        cand = [0.0, 1.0]
        for r in np.roots([c2, c1, c0]) if abs(c2) + abs(c1) > 0 else []:
            if abs(r.imag) < 1e-12 and 0.0 < r.real < 1.0:
                cand.append(float(r.real))
        return float(np.max(np.abs(self.kappa(np.array(cand)))))

    # -- sampling ------------------------------------------------------------------
    def sample(self, m: int, nodes: int = 8) -> dict[str, np.ndarray]:
        """``m + 1`` samples at uniform arc length (t = j / m, both ends included).

        Positions are integrated subinterval by subinterval with ``nodes``-point
        Gauss–Legendre and summed, so every sample is accurate to rounding.

        Returns a dict with ``t``, ``s`` (m+1,), ``xy``, ``tangent`` (m+1, 2) and ``kappa``.
        """
        t = np.linspace(0.0, 1.0, m + 1)
        g, w = gauss_legendre(nodes)
        h = 1.0 / m
        tq = t[:-1, None] + h * g[None, :]
        th = self.theta(tq)
        dx = self.length * h * (np.cos(th) @ w)
        dy = self.length * h * (np.sin(th) @ w)
        xy = np.empty((m + 1, 2))
        xy[0] = (self.x0, self.y0)
        xy[1:, 0] = self.x0 + np.cumsum(dx)
        xy[1:, 1] = self.y0 + np.cumsum(dy)
        ths = self.theta(t)
        return {
            "t": t,
            "s": t * self.length,
            "xy": xy,
            "tangent": np.stack([np.cos(ths), np.sin(ths)], axis=1),
            "kappa": self.kappa(t),
        }
