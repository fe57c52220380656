"""Hand-drawn cues on a composition's strands: width noise, line jitter, depth cue (seed §3).

The design renderer's artifacts (:mod:`engine.render.noise`, :mod:`engine.render.depth`)
applied to every strand of a composition, so guide bands, design cords and posed
forms are drawn by the same hand:

* **bands** (design cords, guide curves) get exactly the knotwork's profile
  (:func:`engine.render.runs.profiles`): the centre line moved along its normal
  by the jitter J(s), the width ``d(s)·w + W_s``, the outline thickened by the
  depth line weight near its above crossings. Pieces, halos and line art are
  then inflated from these per-sample widths.
* **forms**: the posed form moves with its jittered guide portion, and every
  line point's offset from the centre line is scaled by
  ``d(σ) · (1 + W(σ)/(2·h))`` (h the form's half-width), so the body swells where
  it goes over, narrows where it goes under, and its outline wavers like a band's
  edge, the interior lines keeping their place inside it.

Strand i draws its noise from ``default_rng([seed, i])`` (W, then J), so the same
seed gives the same bytes and another seed other bytes. With neither option
the composition is returned unchanged (the same object), so the output is
byte-identical to drawing without this module.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from engine.curves.tips import Tips
from engine.elements.frame import curve_frame
from engine.elements.narrowing import ROOM, need
from engine.render.depth import depth_cue, smootherstep
from engine.render.noise import CLIP, cord_noise, jitter_curve
from engine.render.pieces import CordInput
from engine.render.runs import profiles
from engine.render.style import ArtifactStyle, DepthStyle, RenderStyle

from .build import Composition
from .pieces import half_width
from .strands import Strand

__all__ = ["hand_drawn"]


def hand_drawn(comp: Composition, *, outline_width: float, gap: float,
               artifacts: ArtifactStyle | None = None,
               depth: DepthStyle | None = None) -> Composition:
    """``comp`` with every strand drawn by hand (see the module docstring)."""
    if artifacts is None and depth is None:
        return comp
    strands = []
    for i, strand in enumerate(comp.strands):
        cs = comp.crossing_s(i)
        above = comp.states(i).copy() if cs.size else np.zeros(0, dtype=bool)
        if strand.kind == "band":
            strands.append(_band(i, strand, cs, above, outline_width, gap, artifacts, depth))
        else:
            strands.append(_form(i, strand, cs, above, artifacts, depth))
    return replace(comp, strands=tuple(strands))


def _band(i: int, strand: Strand, cs: np.ndarray, above: np.ndarray, outline_width: float,
          gap: float, artifacts: ArtifactStyle | None, depth: DepthStyle | None) -> Strand:
    style = RenderStyle(cord_width=strand.width, outline_width=outline_width, gap=gap,
                        artifacts=artifacts, depth=depth)
    cord = CordInput(strand.curve, cs, above, Tips.none(), noise_key=i)
    (prof,) = profiles([cord], style)
    return replace(strand, curve=prof.cord.curve, widths=prof.width, outlines=prof.outline,
                   hand_drawn=True)


def _form(i: int, strand: Strand, cs: np.ndarray, above: np.ndarray,
          artifacts: ArtifactStyle | None, depth: DepthStyle | None) -> Strand:
    posed = strand.posed
    assert posed is not None
    curve = strand.curve
    half = max(half_width(strand), 1e-6)

    def factor(sig: np.ndarray) -> np.ndarray:
        f = np.ones(sig.shape)
        if depth is not None:
            f = f * depth_cue(sig, cs, above, curve.length, curve.closed, depth)
        if width_noise is not None:  # set below, with the artifacts
            f = f * (1.0 + width_noise(sig) / (2.0 * half))
        return f

    moved = curve
    width_noise = None
    if artifacts is not None:
        width_noise, jitter = cord_noise(artifacts, i, curve.length, curve.closed)
        # A form is its own width: keep the jitter off its narrowest turns as a band does.
        room = _form_room(curve, half, CLIP * (artifacts.amplitude / 2 + artifacts.jitter))
        moved = jitter_curve(curve, jitter, None, room)
    lines = []
    for ln in posed.lines:
        # Re-posed on the moved curve's own normals, so the σ cuts stay exact.
        base, _, normal = curve_frame(moved, ln.sigma)
        d = factor(ln.sigma) * ln.d
        # A swell or a wobble never pushes a line past the centre of curvature of a
        # tight turn the pose narrowed the form for (engine.elements.narrowing).
        n = need(moved, ln.sigma, d)
        d = np.where(n > ROOM, d * ROOM / np.where(n > ROOM, n, 1.0), d)
        xy = base + d[:, None] * normal
        lines.append(replace(ln, xy=xy))
    return replace(strand, curve=moved, posed=replace(posed, curve=moved, lines=tuple(lines)),
                   hand_drawn=True)


def _form_room(curve, half: float, budget: float) -> np.ndarray:
    """1 where the guide bends gently, easing to 0 where ``half`` + noise nears 1/|κ|."""
    with np.errstate(divide="ignore"):
        headroom = 1.0 / np.abs(curve.kappa) - half
    if budget <= 0:
        return np.ones(len(curve))
    return smootherstep(headroom / (3 * budget) - 1.0)
