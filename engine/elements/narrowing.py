"""A posed form narrowed where its guide turns tighter than the form is wide.

A line point posed at distance d from the guide, where the guide's signed
curvature is κ, lies on the inside of the turn when d·κ > 0, and the line
folds over itself there (its points run backwards: the parallel-curve
theorem's ``1 − d·κ`` changes sign) once d·κ ≥ 1 — the radius of curvature
1/|κ| is smaller than the body's half-width on that side. Defect
14-comp-bird-on-triskele-lines drew exactly that in the triskele's eyes.

Where a form's *need* n(σ) = max over its line points at σ of d·κ exceeds
:data:`ROOM` (the share of the radius a form may fill, so its inner edge keeps
a radius of its own), every distance there is multiplied by a factor f(σ) =
ROOM / n(σ) ≤ 1; each such point's dip eases in and out with a smootherstep
over :func:`ease_length` either side, and f is the lower envelope of the dips
— so f ≤ ROOM / n wherever the form is too wide and the body narrows smoothly,
as a serpent's body squeezes round a tight bend. Where the guide is gentle
f = 1 and the form is posed exactly as drawn.

A form that would have to narrow below :data:`MIN_NARROWING` of its width
(its eye, wings and legs squeezed into a line) is not drawn:
:class:`engine.errors.FormFoldError` names the arc lengths of the guide where it
is too wide, the radius of curvature there and the half-width it would need.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.errors import FormFoldError
from engine.render.depth import smootherstep

__all__ = ["MIN_NARROWING", "ROOM", "ease_length", "fold_error", "narrowing", "need"]

#: The share of the radius of curvature a form may reach into on the inside of a turn.
ROOM = 0.85
#: The narrowest a form may be made (a fraction of its width) before it is refused.
MIN_NARROWING = 0.5
#: Spacing (cells) of the arc-length grid the factor is computed on.
_STEP = 0.005


def ease_length(half_width: float) -> float:
    """Arc length (cells) over which a narrowing eases in and out: twice the half-width,
    at least a tenth of a cell."""
    return max(2.0 * half_width, 0.1)


def fold_error(name: str, spans: Sequence[tuple[float, float]], radius: float,
               half_width: float, fraction: float, where: str,
               element: int | None = None) -> FormFoldError:
    """The refusal of a form too wide for its guide at the arc lengths ``spans``, ``where``
    saying whose arc length they are ("of its guide (length 96.1)"); prefixed with the
    element when known. Radius, half-width and fraction are the worst place's."""
    head = f"elements[{element}]: " if element is not None else ""
    at = ", ".join(f"{a:.4g}–{b:.4g}" for a, b in spans[:6]) + (", …" if len(spans) > 6 else "")
    return FormFoldError(
        f"{head}form {name!r} is wider than its guide turns at arc length{'s' * (len(spans) > 1)} "
        f"{at} {where}: radius of curvature {radius:.3g} < "
        f"half-width {half_width:.3g}, so it would fold over itself; narrowed to fit it "
        f"would keep {fraction:.0%} of its width (at least {MIN_NARROWING:.0%}): pose it "
        "smaller (scale), on a gentler guide, or on a portion (start, end) that avoids it",
        spans=spans, radius=radius, half_width=half_width, fraction=fraction,
        element=element, limit=round(radius, 6))


def _kappa(curve: SampledCurve, sigma: np.ndarray) -> np.ndarray:
    if curve.closed:
        grid = np.append(curve.s, curve.s[0] + curve.length)
        kap = np.append(curve.kappa, curve.kappa[0])
        return np.interp(np.mod(sigma - curve.s[0], curve.length) + curve.s[0], grid, kap)
    return np.interp(sigma, curve.s, curve.kappa)


def need(curve: SampledCurve, sigma: np.ndarray, d: np.ndarray) -> np.ndarray:
    """d·κ(σ) of every point: ≥ 1 where the point lies past the centre of curvature."""
    return np.asarray(d, dtype=np.float64) * _kappa(curve, np.asarray(sigma, dtype=np.float64))


def narrowing(curve: SampledCurve, points: Sequence[tuple[np.ndarray, np.ndarray]],
              s0: float, s1: float, name: str = "form"):
    """The factor f(σ) of the module docstring, as a function of σ.

    Args:
        curve: the guide curve.
        points: ``(σ, d)`` arrays of every posed line (d already scaled).
        s0, s1: the portion of the curve the form covers.
        name: the form's name, for the error.

    Returns:
        ``f(sigma) -> factors``, or None where the form fits as drawn (f = 1).

    Raises:
        FormFoldError: where the form would have to narrow below
            :data:`MIN_NARROWING`.
    """
    sig = np.concatenate([np.asarray(s, dtype=np.float64) for s, _ in points])
    d = np.concatenate([np.asarray(x, dtype=np.float64) for _, x in points])
    n = need(curve, sig, d)
    if not (n > ROOM).any():
        return None
    half = float(np.abs(d).max())
    grid = np.arange(s0, s1 + _STEP, _STEP)
    # Each line point's need in its cell of the grid, each side of the guide apart
    # (its worst point), then the curvature read on the grid too, so a sharp peak of κ
    # between two line samples is not missed.
    cell = np.clip(np.rint((sig - s0) / _STEP).astype(np.int64), 0, len(grid) - 1)
    reach = np.zeros((2, len(grid)))
    np.maximum.at(reach[0], cell, np.maximum(d, 0.0))
    np.maximum.at(reach[1], cell, np.maximum(-d, 0.0))
    for k in (0, 1):  # a point's reach covers its neighbouring cells of the grid too
        r = reach[k]
        reach[k] = np.maximum(r, np.maximum(np.roll(r, 1), np.roll(r, -1)))
    kap = _kappa(curve, grid)
    on_grid = np.maximum(reach[0] * np.maximum(kap, 0.0), reach[1] * np.maximum(-kap, 0.0))
    need_at = np.zeros(len(grid))
    np.maximum.at(need_at, cell, n)
    need_at = np.maximum(need_at, on_grid)
    tight = np.flatnonzero(need_at > ROOM)
    raw = ROOM / need_at[tight]
    worst = int(np.argmin(raw))
    if raw[worst] < MIN_NARROWING:
        at = int(tight[worst])
        # Every run of too-tight cells of the grid: all the places a designer must avoid.
        bad = tight[raw < MIN_NARROWING]
        runs = np.split(bad, np.flatnonzero(np.diff(bad) > 1) + 1)
        spans = [(float(grid[r[0]]), float(grid[r[-1]])) for r in runs]
        radius = 1.0 / abs(float(kap[at])) if kap[at] != 0.0 else 0.0
        side = 0 if kap[at] > 0 else 1
        raise fold_error(name, spans, radius, float(reach[side, at]), float(raw[worst]),
                         f"of the portion [{s0:.4g}, {s1:.4g}]")
    ease = ease_length(half)
    k = max(1, int(np.ceil(ease / _STEP)))
    offsets = np.arange(-k, k + 1)
    dips = 1.0 - (1.0 - raw)[:, None] * smootherstep(1.0 - np.abs(offsets) / k)[None, :]
    where = tight[:, None] + offsets[None, :]
    inside = (where >= 0) & (where < len(grid))
    factor = np.ones(len(grid))
    np.minimum.at(factor, where[inside], dips[inside])

    def f(sigma: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(sigma, dtype=np.float64), grid, factor)

    return f
