"""Standard curve segments of a grid cord (seed §2, docs/DESIGN.md §4).

A traced cord is cut at one *anchor* per site visit; one standard segment joins
the anchors of consecutive sites. Anchors:

* **crossing** (class ``CROSS``): the site itself, heading along the step, κ = 0;
* **rounded mirror** (``SINGLE``, ``END``, ``CHAIN``): the *apex* at distance
  ``h`` from the mirror line, on the cord's side of it, on the perpendicular
  through the site; heading parallel to the mirror; κ = sign(turn)·K(class).
  The class counts the neighbouring visits that are mirrors turning the same
  way (0 → ``SINGLE``, 1 → ``END``, 2 → ``CHAIN``);
* **wall run** (``WALL``): a mirror visit one of whose neighbours is a mirror
  turning the other way — the cord runs in a corridor half a cell wide
  between two parallel walls of breaks (or a wall and the border), bouncing
  from one to the other. Its anchor is on the corridor's centre line, ``½·½``
  from both mirror lines, heading along them, κ = 0: consecutive wall anchors
  join by straight segments, so the cord runs straight and parallel to the
  walls at constant clearance instead of snaking between apexes. This is the
  seed's *curve sweetening* for the turn pattern "+ −" (an S-bend) along a
  wall: the pattern of alternating turns at consecutive sites is replaced by a
  straight run, its ends joined G2 to the 45° crossings before and after;
* **corner into a corridor** (``WALL_END``): the end of a corner chain beside a
  corridor anchors on the corridor's middle too, so the corner turns into the
  corridor (a frame of breaks half a cell inside the border runs straight
  along its sides). Its curvature is the smallest K_we ≥ 0 with which every
  segment through it fits |κ| ≤ 2/w (:attr:`SegmentStyle.wall_end_curvature`):
  0 for most styles — then the corridor is exactly straight — and a little
  more for cords wider than about 0.35, whose G2 quarter turn from one
  corridor's middle into the next needs it (the corridor then bends by a few
  thousandths of a cell near the corner). The widest cords (≳ 0.4) have no
  such K and keep the corner's apex;
* **pointed tip** (``TIP``, pointed style, bounces between two crossings): a
  rounded apex like the others, but ``tip_length`` further from the mirror
  (``h_tip = h + tip_length``) with its own curvature K_tip. The centre line
  stays G2 with 45° crossings; the renderer draws the sharp point on the
  band's outer edge, reaching back to the rounded apex's clearance (Bain's
  pointed knotwork: the outer line comes to a point, the inner line stays
  round). :func:`engine.curves.tips.tip_point` gives where that point goes.

Segments are fitted once in a *canonical frame* — start site at the origin,
step direction (1, 1) (chain code 1), end site at (½, ½) — and cached; every
step of every cord is a rotation and translation of one of them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.optimize import minimize_scalar

import engine.defaults as D
from engine.curves.dynamics import Pose, Segment, wrap_angle
from engine.curves.fit import fit_segment
from engine.errors import GeometryError

__all__ = [
    "CHAIN",
    "CROSS",
    "END",
    "SINGLE",
    "TIP",
    "WALL",
    "WALL_END",
    "CanonicalSamples",
    "SegmentStyle",
    "canonical_samples",
    "canonical_segment",
    "corner_curvatures",
    "tip_curvature",
]

#: Anchor classes.
CROSS, SINGLE, END, CHAIN, TIP, WALL, WALL_END = 0, 1, 2, 3, 4, 5, 6
#: Distance of a wall-run anchor from its mirror line: the middle of a corridor
#: half a cell wide. The style rule cord_width + outline + 1.1·gap ≤ ½ keeps the
#: apex clearance h = (cord_width + outline + gap)/2 below it.
WALL_CLEARANCE = 0.25
_STEP = math.pi / 4  # 45°: the unit of chain codes and turns
#: Relative slack on the minimum-radius constraint (rounding of the fits).
_KAPPA_SLACK = 1e-9


def _kappa_limit(cord_width: float) -> float:
    return 2.0 / cord_width


def _apex_clearance(cord_width: float, outline_width: float, gap: float) -> float:
    """h: the bands on either side of a mirror are exactly ``gap`` apart."""
    return 0.5 * (cord_width + outline_width + gap)


def _check_style(cord_width: float, h: float) -> None:
    if cord_width <= 0.0:
        raise GeometryError(f"cord width must be positive, got {cord_width}")
    if h < cord_width / 2:
        raise GeometryError(
            f"apex clearance {h:.4f} < half the cord width {cord_width / 2:.4f}: "
            "outline width and gap must not be negative"
        )
    if 0.5 - h < cord_width / 2:
        raise GeometryError(
            f"cord too wide for a cell: corner radius 0.5 − h = {0.5 - h:.4f} is below "
            f"half the cord width {cord_width / 2:.4f} "
            f"(h = (cord_width + outline_width + gap)/2 = {h:.4f}); "
            "use cord_width + outline_width + gap ≤ 1 − cord_width"
        )


def _cross_to_apex(h: float, k: float) -> Segment:
    """Canonical crossing → left-turning apex of a vertical mirror at (½, ½)."""
    return fit_segment(Pose(0.0, 0.0, _STEP, 0.0), Pose(0.5 - h, 0.5, 2 * _STEP, k))


def _corner(h: float, k0: float, k1: float) -> Segment:
    """Canonical apex of an 'h' mirror at 0 → apex of a 'v' mirror at (½, ½), both left."""
    return fit_segment(Pose(0.0, h, 0.0, k0), Pose(0.5 - h, 0.5, 2 * _STEP, k1))


def _cost(segments: list[Segment], kmax: float) -> float:
    over = sum(max(0.0, s.max_abs_kappa() - kmax) ** 2 for s in segments)
    return sum(s.smoothness() for s in segments) + 1e6 * over


def _smoothest(pieces: Callable[[float], list[Segment]], kmax: float) -> float:
    """The apex curvature in [0, kmax] minimising :func:`_cost` of ``pieces(k)``."""
    best = minimize_scalar(
        lambda k: _cost(pieces(k), kmax),
        bounds=(0.0, kmax),
        method="bounded",
        options={"xatol": 1e-10, "maxiter": 200},
    )
    return float(best.x)


@lru_cache(maxsize=512)  # an evolving population visits many styles
def corner_curvatures(cord_width: float, h: float) -> tuple[float, float, float]:
    """(K_single, K_end, K_chain) for apex clearance ``h`` and cord width ``w``.

    * K_chain = 1/(½ − h): the circle through the four apexes of a 1 × 1 free
      loop, so corner-to-corner pieces are exact arcs;
    * K_single minimises ∫κ'² ds of the crossing → apex piece;
    * K_end minimises ∫κ'² ds of crossing → apex(K) plus the symmetric corner
      apex(K) → apex(K);

    both bounded by |κ| ≤ 2/w everywhere on those pieces.

    Raises:
        GeometryError: when the style admits no such curvatures.
    """
    _check_style(cord_width, h)
    kmax = _kappa_limit(cord_width)
    k_chain = 1.0 / (0.5 - h)
    try:
        k_single = _smoothest(lambda k: [_cross_to_apex(h, k)], kmax)
        k_end = _smoothest(lambda k: [_cross_to_apex(h, k), _corner(h, k, k)], kmax)
    except GeometryError as e:  # a fit failed inside the search
        raise GeometryError(f"no corner curvature fits this style (h = {h:.4f}): {e}") from e
    pieces = [_cross_to_apex(h, k_single), _cross_to_apex(h, k_end), _corner(h, k_end, k_end)]
    worst = max(s.max_abs_kappa() for s in pieces)
    if worst > kmax * (1 + _KAPPA_SLACK):
        raise GeometryError(
            f"cord width {cord_width} too large: the smoothest corners need radius "
            f"{1 / worst:.4f} < w/2 = {cord_width / 2:.4f}"
        )
    return k_single, k_end, k_chain


@lru_cache(maxsize=512)
def tip_curvature(cord_width: float, h_tip: float) -> float:
    """K_tip minimising ∫κ'² ds of the crossing → tip piece, with |κ| ≤ 2/w.

    Raises:
        GeometryError: when no tip of this height fits.
    """
    kmax = _kappa_limit(cord_width)
    try:
        k = _smoothest(lambda k: [_cross_to_apex(h_tip, k)], kmax)
    except GeometryError as e:
        raise GeometryError(f"no pointed tip fits this style (h_tip = {h_tip:.4f}): {e}") from e
    if _cross_to_apex(h_tip, k).max_abs_kappa() > kmax * (1 + _KAPPA_SLACK):
        raise GeometryError(
            f"pointed tips {h_tip:.4f} from their mirror need a radius below w/2: "
            "reduce the cord width or the tip length"
        )
    return k


@dataclass(frozen=True)
class SegmentStyle:
    """The style parameters that shape the standard segments (hashable: a cache key).

    Attributes:
        cord_width: w, the band width.
        outline_width: ow, the width of the band's outline.
        gap: the crossing gap; also the gap between two bands at a mirror.
        corner: ``"rounded"`` or ``"pointed"``.
        tip_length: how far a pointed tip stands out beyond the rounded outline
            (cell units): the tip's apex keeps ``h + tip_length`` from its mirror.
    """

    cord_width: float = D.CORD_WIDTH
    outline_width: float = D.OUTLINE_WIDTH
    gap: float = D.GAP
    corner: str = D.CORNER
    tip_length: float = 0.12

    def __post_init__(self) -> None:
        if self.corner not in ("rounded", "pointed"):
            raise GeometryError(f"unknown corner style {self.corner!r}: use 'rounded' or 'pointed'")
        if not 0.0 < self.tip_length <= 0.2:
            raise GeometryError(f"tip length must lie in (0, 0.2] cells, got {self.tip_length}")
        _check_style(self.cord_width, self.h)

    @property
    def h(self) -> float:
        """Apex clearance from the mirror line."""
        return _apex_clearance(self.cord_width, self.outline_width, self.gap)

    @property
    def h_tip(self) -> float:
        """Distance of a pointed tip's (rounded) apex from its mirror line."""
        return self.h + self.tip_length

    @cached_property
    def tip_curvature(self) -> float:
        """K_tip: the smoothest apex curvature of the crossing → tip piece."""
        return tip_curvature(self.cord_width, self.h_tip)

    @cached_property
    def curvatures(self) -> tuple[float, float, float]:
        """(K_single, K_end, K_chain)."""
        return corner_curvatures(self.cord_width, self.h)

    @property
    def kappa_limit(self) -> float:
        return _kappa_limit(self.cord_width)

    @property
    def wall_end_curvature(self) -> float | None:
        """K_we, the curvature of a corner's anchor on a corridor's middle; None
        when no curvature lets the corner turn into the corridor within |κ| ≤ 2/w."""
        return _wall_end_curvature(self)


#: Candidate corner-into-corridor curvatures, in units of the curvature limit 2/w.
_WALL_END_STEPS = np.linspace(0.0, 0.9, 19)


@lru_cache(maxsize=512)  # a failed fit raises, and lru_cache does not keep exceptions
def _wall_end_curvature(style: SegmentStyle) -> float | None:
    """The smallest K_we on :data:`_WALL_END_STEPS` with which every segment through
    a ``WALL_END`` anchor fits: from and to a corner apex (``END``, ``CHAIN``)
    and another corner on a corridor (same turn), and along a corridor to a
    ``WALL`` or another corner (opposite turns)."""
    pairs = [(2, END, 2, WALL_END), (2, CHAIN, 2, WALL_END), (2, WALL_END, 2, WALL_END),
             (2, WALL_END, -2, WALL), (2, WALL_END, -2, WALL_END)]
    pairs += [(t1, c1, t0, c0) for t0, c0, t1, c1 in pairs]
    for step in _WALL_END_STEPS.tolist():
        k = step * style.kappa_limit
        try:
            for t0, c0, t1, c1 in pairs:
                _wall_segment(t0, c0, t1, c1, style, k)
        except GeometryError:
            continue
        return k
    return None


def anchor_pose(site: np.ndarray, phi_in: float, turn: int, cls: int, style: SegmentStyle,
                wall_end_k: float | None = None) -> Pose:
    """The anchor of a site visit.

    Args:
        site: the site in cell units (not doubled).
        phi_in: heading of the arriving step (radians).
        turn: turn at the site in units of 45° (0 at a crossing).
        cls: anchor class (``CROSS`` … ``WALL_END``).
        wall_end_k: K_we to use (default: the style's own).

    The segments arriving at and leaving an anchor share this pose (G2 joins).
    """
    x, y = float(site[0]), float(site[1])
    if cls == CROSS:
        if turn != 0:
            raise ValueError("a crossing goes straight through")
        return Pose(x, y, phi_in, 0.0)
    sgn = 1.0 if turn > 0 else -1.0
    psi = phi_in + turn * _STEP / 2  # bisector = the mirror line's direction
    nx, ny = -math.sin(psi), math.cos(psi)
    if cls == TIP:
        d = sgn * style.h_tip
        return Pose(x + d * nx, y + d * ny, psi, sgn * style.tip_curvature)
    if cls in (WALL, WALL_END):
        d = sgn * WALL_CLEARANCE
        if cls == WALL:
            k = 0.0
        else:
            k = sgn * (style.wall_end_curvature or 0.0 if wall_end_k is None else wall_end_k)
        return Pose(x + d * nx, y + d * ny, psi, k)
    d = sgn * style.h
    return Pose(x + d * nx, y + d * ny, psi, sgn * style.curvatures[cls - 1])


@lru_cache(maxsize=1024)
def canonical_segment(turn0: int, cls0: int, turn1: int, cls1: int, style: SegmentStyle) -> Segment:
    """The standard segment of a step with chain code 1 from site (0, 0) to (½, ½).

    Args:
        turn0, cls0: turn (45° units) and anchor class at the start site.
        turn1, cls1: the same at the end site.
        style: the segment style.

    Raises:
        GeometryError: if the segment cannot be fitted or breaks |κ| ≤ 2/w.
    """
    return _wall_segment(turn0, cls0, turn1, cls1, style, None)


def _wall_segment(turn0: int, cls0: int, turn1: int, cls1: int, style: SegmentStyle,
                  wall_end_k: float | None) -> Segment:
    """:func:`canonical_segment` with a given K_we (uncached: the search for K_we)."""
    phi = _STEP  # chain code 1
    start = anchor_pose(np.zeros(2), phi - turn0 * _STEP, turn0, cls0, style, wall_end_k)
    end = anchor_pose(np.array([0.5, 0.5]), phi, turn1, cls1, style, wall_end_k)
    if cls0 == CROSS and cls1 == CROSS:
        return Segment(0.0, 0.0, phi, 0.0, 0.0, 0.0, 0.0, math.sqrt(0.5))
    seg = fit_segment(start, end, turn=wrap_angle(end.heading - start.heading))
    kmax = style.kappa_limit
    if seg.max_abs_kappa() > kmax * (1 + _KAPPA_SLACK):
        raise GeometryError(
            f"standard segment (turn {turn0}, class {cls0}) → (turn {turn1}, class {cls1}) "
            f"needs radius {1 / seg.max_abs_kappa():.4f} < w/2 = {style.cord_width / 2:.4f}: "
            "reduce the cord width, outline or gap"
        )
    return seg


@dataclass(frozen=True, eq=False)
class CanonicalSamples:
    """A canonical segment sampled at ``m + 1`` uniform arc lengths (both ends)."""

    segment: Segment
    s: np.ndarray
    xy: np.ndarray
    tangent: np.ndarray
    kappa: np.ndarray

    @property
    def m(self) -> int:
        return int(self.s.shape[0]) - 1


@lru_cache(maxsize=1024)
def canonical_samples(
    turn0: int, cls0: int, turn1: int, cls1: int, style: SegmentStyle, spacing: float
) -> CanonicalSamples:
    """:func:`canonical_segment` sampled at spacing ≤ ``spacing`` (read-only arrays)."""
    seg = canonical_segment(turn0, cls0, turn1, cls1, style)
    m = max(2, math.ceil(seg.length / spacing - 1e-9))
    smp = seg.sample(m)
    arrays = [smp["s"], smp["xy"], smp["tangent"], smp["kappa"]]
    for a in arrays:
        a.setflags(write=False)
    return CanonicalSamples(seg, *arrays)
