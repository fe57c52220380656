"""Hand-drawn vector noise along a cord (docs/DESIGN.md §4 "Hand-drawn noise"; seed §3).

The seed models the hand's variation perpendicular to the stroke as an
arrival process: new variation arrives along the arc length at exponentially
distributed intervals (rate λ per cell), and each walk between two arrivals,
of length ``s1``, is a zero-seeking Brownian bridge, scaled by

    W_s = sqrt(s (s1 − s) / s1) · f(N(0, 1)),   0 < s < s1,

so the ends of consecutive walks meet (W = 0 at every arrival). Here:

1. **Arrivals** (:func:`arrivals`): the walk boundaries ``0 = a_0 < a_1 < … <
   a_n = L`` of one noise function of length L, intervals drawn from Exp(λ);
   the last walk is cut at L (λ = 0: one walk over the whole of L).
2. **Bridge** (:func:`brownian_bridge`): inside each walk the bridge is drawn
   at evenly spaced interior knots (about :data:`KNOT_SPACING` apart) by the
   zero-seeking recursion ``B_{j+1} = B_j (s1 − t_{j+1})/(s1 − t_j) +
   sqrt((t_{j+1} − t_j)(s1 − t_{j+1})/(s1 − t_j)) · Z_j`` whose value at t has
   exactly the standard deviation sqrt(t (s1 − t)/s1) of W_s above; both ends
   are exactly 0.
3. **f**: the values are scaled by ``amplitude / sqrt(1/(4λ))`` (a walk of the
   mean length 1/λ has standard deviation ``amplitude`` at its middle) and
   saturated smoothly, ``v ← A·tanh(v/A)`` with ``A = min(CLIP·amplitude,
   BEND·(2h)²)``, h the knot spacing in the walk (s1/2 for one knot): f is
   bounded, and a short walk cannot bend the edge sharply (a bump of height A
   over 2h has |W''| ≈ 8A/(2h)² ≤ 8·BEND).
4. **Smoothing**: a periodic C2 cubic spline through all knots (the zeros at
   the arrivals included), so W is C2, zero at every arrival and periodic in
   L. Edges of ``w + W`` stay smooth enough for the radius condition.

These functions are "expensive, so kept short and looped": one is drawn per
cord (:func:`cord_noise`) over ``loop_length`` cells and repeated along the
cord; on a closed cord the loop is shortened to divide the cord's length
(:func:`loop_period`), so the band closes without a jump. A second function of
the same process, of amplitude ``jitter`` and with arrivals
:data:`JITTER_SLOWER` times rarer, moves the line itself along its normal
(:func:`jitter_curve`), tapered to zero near pointed tips and kinks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

from .depth import smootherstep
from .style import ArtifactStyle

__all__ = [
    "BEND",
    "CLIP",
    "JITTER_SLOWER",
    "KNOT_SPACING",
    "NoiseFunction",
    "arrivals",
    "brownian_bridge",
    "cord_noise",
    "jitter_curve",
    "loop_period",
    "noise_function",
]

#: Largest spacing (cells) of the bridge's knots inside a walk.
KNOT_SPACING = 0.25
#: Saturation of f, in amplitudes.
CLIP = 2.5
#: Bound on a walk's height per squared walk length (cells⁻¹): |W''| ≲ 8·BEND.
BEND = 0.1
#: The jitter's arrivals come this many times less often than the width's: a
#: moved centre line bends by J'' itself (the width's edges by W''/2 only), and
#: on the inside of a turn that bend is magnified by 1/(1 − κ·w/2); so the hand's
#: drift in position is slow, its variation in pressure (width) quicker.
JITTER_SLOWER = 4.0
#: Walks shorter than this (cells) get no interior knot (they stay at zero).
_MIN_WALK = 0.01
#: Arc length (cells) over which the jitter fades out towards a tip or kink.
_TAPER = 0.6


def _rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


def arrivals(rng: np.random.Generator | int | None, rate: float, length: float) -> np.ndarray:
    """Walk boundaries on ``[0, length]``: 0, the arrivals of a Poisson process, length.

    Args:
        rng: a generator, or a seed for one.
        rate: arrivals per cell (λ); intervals are Exp(λ), mean 1/λ. 0: none.
        length: the length covered.

    Returns:
        (n + 1,) strictly increasing, first 0.0 and last ``length``.
    """
    gen = _rng(rng)
    if rate <= 0:
        return np.array([0.0, float(length)])
    out = [0.0]
    at = 0.0
    while True:
        # Draw in blocks (the same stream of draws whatever the block size).
        gaps = gen.exponential(1.0 / rate, size=max(8, int(2 * rate * length) + 8))
        for g in gaps.tolist():
            at += g
            if at >= length:
                out.append(float(length))
                return np.array(out)
            if at > out[-1]:
                out.append(at)


def brownian_bridge(rng: np.random.Generator | int | None, s1: float, t: np.ndarray) -> np.ndarray:
    """A standard Brownian bridge on ``[0, s1]`` at the increasing points ``t``.

    Drawn by the zero-seeking recursion of the module docstring; points at 0
    or ``s1`` are exactly 0, and the value at t has variance t (s1 − t)/s1.
    """
    gen = _rng(rng)
    t = np.asarray(t, dtype=np.float64)
    out = np.zeros(t.shape)
    b, prev = 0.0, 0.0
    inner = np.flatnonzero((t > 0) & (t < s1))
    z = gen.standard_normal(inner.size)
    for n, i in enumerate(inner.tolist()):
        ti = float(t[i])
        rest, left = s1 - ti, s1 - prev
        b = b * rest / left + np.sqrt((ti - prev) * rest / left) * float(z[n])
        out[i] = b
        prev = ti
    return out


@dataclass(frozen=True, eq=False)
class NoiseFunction:
    """One short noise function W on ``[0, period)``, evaluated periodically (looped).

    Attributes:
        period: its length L, cells.
        walks: (n + 1,) the walk boundaries (arrivals), 0 … period.
        knots: (K,) all knot positions, the walk boundaries included.
        values: (K,) the scaled bridge values at the knots: 0 at every arrival.
    """

    period: float
    walks: np.ndarray
    knots: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        if np.any(self.values):
            spline = CubicSpline(self.knots, self.values, bc_type="periodic")
        else:
            spline = None
        object.__setattr__(self, "_spline", spline)

    def __call__(self, s: np.ndarray | float, nu: int = 0) -> np.ndarray:
        """W (or its ``nu``-th derivative) at arc lengths ``s``, looped with the period."""
        s = np.mod(np.asarray(s, dtype=np.float64), self.period)
        if self._spline is None:  # type: ignore[attr-defined]
            return np.zeros(s.shape)
        return self._spline(s, nu)  # type: ignore[attr-defined]


def noise_function(
    rng: np.random.Generator | int | None, amplitude: float, rate: float, period: float
) -> NoiseFunction:
    """Draw one noise function of length ``period`` (see the module docstring).

    Args:
        rng: a generator, or a seed for one.
        amplitude: standard deviation (cells) at the middle of a walk of mean length.
        rate: arrivals per cell.
        period: the loop length, cells.
    """
    gen = _rng(rng)
    walks = arrivals(gen, rate, period)
    mean_walk = 1.0 / rate if rate > 0 else float(period)
    scale = amplitude / np.sqrt(mean_walk / 4)
    knots, values = [0.0], [0.0]
    for a, b in zip(walks[:-1].tolist(), walks[1:].tolist(), strict=True):
        s1 = b - a
        inner = 0 if s1 < _MIN_WALK else max(1, int(np.ceil(s1 / KNOT_SPACING)) - 1)
        t = s1 * np.arange(1, inner + 1) / (inner + 1)
        v = scale * brownian_bridge(gen, s1, t)
        h2 = 2 * s1 / (inner + 1)  # the span of one bump between knots
        cap = min(CLIP * amplitude, BEND * h2 * h2)
        if cap > 0:
            v = cap * np.tanh(v / cap)
        else:
            v = np.zeros_like(v)
        knots.extend((a + t).tolist())
        values.extend(v.tolist())
        knots.append(b)
        values.append(0.0)
    return NoiseFunction(float(period), walks, np.array(knots), np.array(values))


def loop_period(loop_length: float, cord_length: float, closed: bool) -> float:
    """The period actually looped: ``loop_length``, or on a closed cord the nearest
    length that divides the cord's length a whole number (≥ 1) of times."""
    if not closed:
        return float(loop_length)
    turns = max(1, round(cord_length / loop_length))
    return float(cord_length) / turns


def cord_noise(
    artifacts: ArtifactStyle, key: int, length: float, closed: bool
) -> tuple[NoiseFunction, NoiseFunction]:
    """The width noise W and the jitter J of one cord.

    Drawn from ``numpy.random.default_rng([artifacts.seed, key])`` (W first,
    then J), so a cord's noise depends only on the seed, its key and its length.
    """
    gen = np.random.default_rng([int(artifacts.seed), int(key)])
    period = loop_period(artifacts.loop_length, length, closed)
    width = noise_function(gen, artifacts.amplitude, artifacts.rate, period)
    jitter = noise_function(gen, artifacts.jitter, artifacts.rate / JITTER_SLOWER, period)
    return width, jitter


def _taper(curve: SampledCurve, fixed: np.ndarray) -> np.ndarray:
    """1 far from the arc lengths ``fixed``, easing (C2) to exactly 0 within _TAPER/4 of them."""
    out = np.ones(len(curve))
    for f in fixed.tolist():
        d = np.abs(curve.s - f)
        if curve.closed:
            d = np.minimum(d, curve.length - d)
        out *= smootherstep((d - _TAPER / 4) / (0.75 * _TAPER))
    return out


def jitter_curve(
    curve: SampledCurve,
    jitter: NoiseFunction,
    fixed: np.ndarray | None = None,
    scale: np.ndarray | None = None,
) -> SampledCurve:
    """The centre line moved along its normal by J(s): ``c(s) + J(s)·N(s)``.

    The arc-length parameter ``s`` (and so every crossing's arc length) is
    kept; tangents and curvatures are recomputed from the moved samples.
    Near the arc lengths ``fixed`` (pointed tips) and at kinks J fades to
    exactly zero, so those samples, tangents and tip points stay as they were.
    ``scale``: (N,) an extra factor per sample (the room left by the radius
    condition in tight turns).
    """
    pin: list[float] = [] if fixed is None else np.asarray(fixed, dtype=np.float64).ravel().tolist()
    pin += [float(curve.s[k % len(curve)]) for k in curve.kinks]
    j = jitter(curve.s) * _taper(curve, np.array(pin))
    if scale is not None:
        j = j * scale
    if not np.any(j):
        return curve
    xy = curve.xy + j[:, None] * curve.normal
    s = curve.s
    if curve.closed:
        n = len(curve)
        ss = np.concatenate([s[-2:] - curve.length, s, s[:2] + curve.length])
        pp = np.vstack([xy[-2:], xy, xy[:2]])
        sl = slice(2, 2 + n)
    else:
        ss, pp, sl = s, xy, slice(None)
    with np.errstate(divide="ignore", invalid="ignore"):
        d1 = np.stack([np.gradient(pp[:, 0], ss), np.gradient(pp[:, 1], ss)], axis=-1)
        d2 = np.stack([np.gradient(d1[:, 0], ss), np.gradient(d1[:, 1], ss)], axis=-1)
    d1, d2 = d1[sl], d2[sl]
    speed = np.linalg.norm(d1, axis=1)
    moved = j != 0
    tangent = curve.tangent.copy()
    kappa = curve.kappa.copy()
    tangent[moved] = d1[moved] / speed[moved, None]
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    kappa[moved] = cross[moved] / speed[moved] ** 3
    xy = np.where(moved[:, None], xy, curve.xy)
    if not (np.all(np.isfinite(tangent)) and np.all(np.isfinite(kappa))):
        raise GeometryError("jitter left a sample without a tangent")
    return SampledCurve(s, xy, tangent, kappa, curve.closed, curve.length, curve.kinks)
