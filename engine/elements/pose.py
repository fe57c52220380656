"""Posing a form on a guide curve (seed §3–§5: "forms posed on guide curves").

The form's symmetry, arc length ``s ∈ [0, L]``, is mapped onto the portion
``[s0, s1]`` of a guide curve by a piecewise-linear, increasing σ(s): rigid
segments keep their length (σ' = 1, times ``scale``), stretch segments share
the rest of the portion in proportion to their length. Each line point
``(s, d)`` is placed at ``c(σ(s)) + scale·d·N(σ(s))``.

Arc lengths along the symmetry and distances from it are therefore preserved
exactly in rigid segments; their shape is undistorted (all mutual distances
kept) only where the guide curve is straight, since on a bend the normals fan
out or converge.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

from .form import Form, form_from_dict
from .frame import curve_frame

__all__ = ["PosedForm", "PosedLine", "pose"]


@dataclass(frozen=True, eq=False)
class PosedLine:
    """A line of a posed form: points ``xy`` (m, 2) and where they came from.

    ``s`` (m,) arc length along the form's symmetry, ``sigma`` (m,) along the
    guide curve, ``d`` (m,) distance from the curve in cells (scaled).
    """

    xy: np.ndarray
    s: np.ndarray
    sigma: np.ndarray
    d: np.ndarray
    exterior: bool
    closed: bool
    name: str | None = None


@dataclass(frozen=True, eq=False)
class PosedForm:
    """A form bound to ``curve`` over ``[s0, s1]``; σ(s) maps ``knots_s`` to ``knots_sigma``."""

    form: Form
    curve: SampledCurve
    s0: float
    s1: float
    scale: float
    knots_s: np.ndarray
    knots_sigma: np.ndarray
    lines: tuple[PosedLine, ...]

    def sigma(self, s: np.ndarray | float) -> np.ndarray:
        """σ(s): arc length along the guide curve of the symmetry's arc length ``s``."""
        return np.interp(np.asarray(s, dtype=np.float64), self.knots_s, self.knots_sigma)

    @property
    def exterior(self) -> tuple[PosedLine, ...]:
        return tuple(ln for ln in self.lines if ln.exterior)


def pose(
    form: Form | Mapping[str, Any],
    curve: SampledCurve,
    s0: float = 0.0,
    s1: float | None = None,
    *,
    scale: float = 1.0,
    spacing: float = 0.01,
) -> PosedForm:
    """Pose ``form`` on the portion ``[s0, s1]`` of ``curve`` (default: to its end).

    Args:
        form: a :class:`Form` or its JSON genotype.
        curve: the guide curve; a closed curve's arc length wraps, so ``s1`` may
            exceed its length (at most one lap).
        s0, s1: the portion of the curve the symmetry covers.
        scale: form units to cells (multiplies rigid lengths and distances).
        spacing: sampling of the lines in form units.

    Raises:
        GeometryError: if the portion is empty or out of range, or shorter than
            the rigid segments need (with no stretch segment: than the form).
    """
    form = form_from_dict(form)
    if not (scale > 0.0 and np.isfinite(scale)):
        raise GeometryError(f"scale must be positive, got {scale}")
    if s1 is None:
        s1 = s0 + curve.length if curve.closed else curve.length
    s0, s1 = float(s0), float(s1)
    tol = 1e-9 * max(1.0, curve.length)
    if not s1 > s0:
        raise GeometryError(f"the curve portion [{s0}, {s1}] is empty: s1 must exceed s0")
    if curve.closed:
        if s1 - s0 > curve.length + tol:
            raise GeometryError(
                f"the portion [{s0}, {s1}] is longer than the closed curve ({curve.length:.6g})"
            )
    elif s0 < -tol or s1 > curve.length + tol:
        raise GeometryError(
            f"the portion [{s0}, {s1}] lies outside the open curve [0, {curve.length:.6g}]"
        )
    available = s1 - s0
    rigid = scale * form.rigid_length
    stretch = scale * form.stretch_length
    if stretch == 0.0:
        if available < rigid - tol:
            raise GeometryError(
                f"form {form.name!r} is rigid and {rigid:.6g} long, but the curve portion "
                f"[{s0:.6g}, {s1:.6g}] is only {available:.6g}"
            )
        factor = 0.0
    else:
        if available <= rigid + tol:
            raise GeometryError(
                f"the curve portion [{s0:.6g}, {s1:.6g}] is {available:.6g} long, shorter than "
                f"the rigid segments of form {form.name!r} ({rigid:.6g}): nothing is left to "
                "stretch"
            )
        factor = (available - rigid) / stretch
    seg_len = np.array([
        scale * g.length * (factor if g.kind == "stretch" else 1.0) for g in form.segments
    ])
    knots_s = form.bounds
    knots_sigma = s0 + np.concatenate([[0.0], np.cumsum(seg_len)])
    step = spacing / max(1.0, factor)
    lines = []
    for line in form.lines:
        pts = line.points(step)
        sig = np.interp(pts[:, 0], knots_s, knots_sigma)
        p, _, n = curve_frame(curve, sig)
        d = scale * pts[:, 1]
        lines.append(PosedLine(p + d[:, None] * n, pts[:, 0], sig, d, line.exterior,
                               line.closed, line.name))
    return PosedForm(form, curve, s0, s1, scale, knots_s, knots_sigma, tuple(lines))
