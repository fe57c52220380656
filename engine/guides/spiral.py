"""The golden spiral and the triple spiral (triskele) of the Book of Kells, folio 34r.

**Golden spiral.** The logarithmic spiral ``r(θ) = a e^{bθ}`` with
``b = 2 ln φ / π`` grows by the golden ratio φ every quarter turn. In curvature
form (docs/DESIGN.md §4) its arc length from the pole is ``s = r √(1 + b²) / b`` and
``κ(s) = 1 / (b s)``: curvature ∝ 1/s. It is sampled from the closed form.
``scale`` is the outer radius; the spiral winds ``turns`` times outwards,
anticlockwise, from radius ``scale · φ^(−4 turns)``.

**Triple spiral.** Three golden *double* spirals (whorls) sit at 120° about
the common centre. Each whorl is one line: it winds inwards along a golden arm,
turns through an S-bend at the whorl's eye and winds out again along the
arm's point reflection, interleaved with it, as in the insular spiral roundels.
Leaving a whorl, an S-curve carries the line into the next whorl. The S-bends
and connectors are grown by curvature dynamics (:func:`engine.curves.fit_segment`)
between the spirals' own poses, curvature included, so the whole closed curve
is G2 and three-fold symmetric by construction (each third is the previous one
rotated by 120°). ``scale`` is the distance from the centre to the whorls' outer
edge; ``turns`` is the number of turns of each arm.
"""

from __future__ import annotations

import math

import numpy as np

from engine.curves.dynamics import Pose, Segment
from engine.curves.fit import fit_segment
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.guides.resample import DEFAULT_SPACING, resample_parametric, resample_points

__all__ = ["GOLDEN_B", "PHI", "golden_spiral", "triskele"]

PHI = (1.0 + math.sqrt(5.0)) / 2.0
#: Growth rate of the golden spiral: r = a e^{bθ} grows by φ per quarter turn.
GOLDEN_B = 2.0 * math.log(PHI) / math.pi

# Proportions of the triple spiral, relative to a whorl's outer radius.
_EYE_DISTANCE = 1.2  # centre → eye
#: angle of the in-arm's outer end, relative to the centre → eye direction
_ORIENT = math.radians(212.0)


def _arm(a: float, centre: np.ndarray, psi: float, sign: float = 1.0):
    """r(θ) = centre + sign · a e^{bθ} (cos(θ + ψ), sin(θ + ψ)) and its θ-derivatives."""
    b = GOLDEN_B

    def fn(th: np.ndarray, nu: int) -> np.ndarray:
        th = np.asarray(th, dtype=np.float64)
        e = sign * a * np.exp(b * th)
        c, s = np.cos(th + psi), np.sin(th + psi)
        if nu == 0:
            return np.stack([centre[0] + e * c, centre[1] + e * s], axis=1)
        if nu == 1:
            return np.stack([e * (b * c - s), e * (b * s + c)], axis=1)
        return np.stack([e * ((b * b - 1) * c - 2 * b * s), e * ((b * b - 1) * s + 2 * b * c)],
                        axis=1)

    return fn


def golden_spiral(
    turns: float,
    scale: float,
    *,
    center: tuple[float, float] = (0.0, 0.0),
    rotation: float = 0.0,
    spacing: float = DEFAULT_SPACING,
) -> SampledCurve:
    """The golden spiral of the module docstring (rotation in radians)."""
    if not (turns > 0 and scale > 0):
        raise GeometryError("a spiral needs turns > 0 and scale > 0")
    th1 = 2.0 * math.pi * turns
    a = scale * math.exp(-GOLDEN_B * th1)
    fn = _arm(a, np.asarray(center, dtype=np.float64), rotation - th1)
    return resample_parametric(fn, 0.0, th1, closed=False, spacing=spacing,
                               knots=max(512, int(256 * turns)))


def _pose(fn, th: float, forward: bool) -> Pose:
    p = fn(np.array([th]), 0)[0]
    d1, d2 = fn(np.array([th]), 1)[0], fn(np.array([th]), 2)[0]
    v = math.hypot(*d1)
    k = (d1[0] * d2[1] - d1[1] * d2[0]) / v**3
    if not forward:
        d1, k = -d1, -k
    return Pose(float(p[0]), float(p[1]), math.atan2(d1[1], d1[0]), float(k))


def _dense(fn, t0: float, t1: float, n: int) -> np.ndarray:
    return fn(np.linspace(t0, t1, n), 0)


def _segment_points(seg: Segment, n: int) -> np.ndarray:
    return seg.sample(n)["xy"]


def triskele(
    turns: float,
    scale: float,
    *,
    center: tuple[float, float] = (0.0, 0.0),
    rotation: float = 0.0,
    spacing: float = DEFAULT_SPACING,
) -> SampledCurve:
    """The closed triple spiral of the module docstring (rotation in radians).

    Raises:
        GeometryError: when turns or scale are not positive, or a connector
            cannot be grown.
    """
    if not (turns > 0 and scale > 0):
        raise GeometryError("a spiral needs turns > 0 and scale > 0")
    rw = scale / (_EYE_DISTANCE + 1.0)  # whorl outer radius
    th1 = 2.0 * math.pi * turns
    a = rw * math.exp(-GOLDEN_B * th1)  # inner radius, where the S-bend turns
    dens = max(64, int(400 * turns))
    # Whorl 0: its eye straight above the centre (before rotation).
    alpha = math.pi / 2.0
    eye = _EYE_DISTANCE * rw * np.array([math.cos(alpha), math.sin(alpha)])
    psi = alpha + _ORIENT - th1  # so the arm's outer end lies at angle alpha + _ORIENT
    arm_in = _arm(a, eye, psi, 1.0)  # walked inwards: θ from th1 down to 0
    arm_out = _arm(a, eye, psi, -1.0)  # its reflection through the eye, walked outwards
    p_in_start = _pose(arm_in, th1, forward=False)
    p_in_end = _pose(arm_in, 0.0, forward=False)
    p_out_start = _pose(arm_out, 0.0, forward=True)
    p_out_end = _pose(arm_out, th1, forward=True)
    bend = fit_segment(p_in_end, p_out_start, turn=0.0)
    # The connector to whorl 1 (whorl 0 rotated by 120°).
    c, s = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    nx, ny = c * p_in_start.x - s * p_in_start.y, s * p_in_start.x + c * p_in_start.y
    nxt = Pose(nx, ny, p_in_start.heading + 2 * math.pi / 3, p_in_start.kappa)
    turn = (nxt.heading - p_out_end.heading) % (2 * math.pi)
    if turn > 1.5 * math.pi:
        turn -= 2 * math.pi
    connector = fit_segment(p_out_end, nxt, turn=turn)
    third = np.vstack([
        _dense(arm_in, th1, 0.0, dens)[:-1],
        _segment_points(bend, 64)[:-1],
        _dense(arm_out, 0.0, th1, dens)[:-1],
        _segment_points(connector, 128)[:-1],
    ])
    parts = []
    for k in range(3):
        ang = rotation + 2 * math.pi * k / 3
        rot = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
        parts.append(third @ rot.T)
    pts = np.vstack(parts) + np.asarray(center, dtype=np.float64)
    return resample_points(pts, closed=True, spacing=spacing)
