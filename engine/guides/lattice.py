"""Lattice-gas walks with random moves: guide curves for posing snakes (seed §2, §5).

"Addition of random moves can provide more variety"; "an LGA with a higher
degree of freedom was used to design guide curves to pose each of the snakes".

The particle walks from cell to cell of a p × q grid: it stands on cell
``(i, j)`` (``0 ≤ i < p``, ``0 ≤ j < q``; its centre is ``(i + ½, j + ½)`` in
cell units), so the smoothed curve keeps about half a cell clear of the
border. It moves on the Moore neighbourhood (all eight chain codes, docs/DESIGN.md §1):

* at every step, with probability ``random_moves``, it turns by one of ±45°,
  ±90° (uniformly); otherwise it runs straight. It never reverses.
* at the border it reflects like a mirror (the component of its step that
  would leave the frame is negated: a diagonal turns by 90°). Where that
  mirror image would reverse it or still leave the frame (running square
  into a wall, or diagonally into a corner), it takes the allowed direction
  with the smallest turn instead, a random one among equals.
* it avoids running along an edge it has already run along (either way) when
  any other allowed direction exists, so strands do not lie on top of each
  other.

An open walk takes ``steps`` steps. A **closed** walk takes ``steps`` steps and
then *homes*: each further step is the allowed move (turn ≤ 90°, no reversal,
inside the frame; ≤ 135° after many tries in a cramped grid) that brings it
nearest to its start, preferring unused edges and straighter moves and, on
arrival, an arrival direction close to its first departure, until it stands on
its start again. It is then closed by the periodic B-spline below.

The cell centres (in cell units) are the control points of a uniform cubic
B-spline (:mod:`engine.guides.spline`): C2, hence G2, free of cusps since the
walk never reverses, and inside the convex hull of the walk, so inside the
grid. Open walks are clamped (the curve starts and ends on the end cells).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.chain import CHAIN_VECTORS
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.guides.resample import DEFAULT_SPACING
from engine.guides.spline import bspline_curve

__all__ = ["LatticeWalk", "lattice_curve", "lattice_walk"]

_TURNS = np.array([-2, -1, 1, 2])


@dataclass(frozen=True, eq=False)
class LatticeWalk:
    """A walk: ``points`` (n + 1, 2) int64 cells (i, j), ``codes`` (n,) chain codes.

    A closed walk ends on its first point.
    """

    points: np.ndarray
    codes: np.ndarray
    closed: bool


def _inside(x: int, y: int, hi: tuple[int, int]) -> bool:
    return 0 <= x <= hi[0] and 0 <= y <= hi[1]


def _turn(a: int, b: int) -> int:
    d = (b - a) % 8
    return d - 8 if d > 4 else d


def _edge(ax: int, ay: int, bx: int, by: int) -> tuple[int, int, int, int]:
    """The edge between two cells, the same either way round."""
    return (ax, ay, bx, by) if (ax, ay) <= (bx, by) else (bx, by, ax, ay)


class _Walker:
    """The particle of the module docstring: the cell it stands on and the direction it
    heads in, the walk so far, and the edges it has run along."""

    def __init__(self, x: int, y: int, code: int, hi: tuple[int, int]) -> None:
        self.x, self.y, self.code, self.hi = x, y, code, hi
        self.pts = [(x, y)]
        self.codes: list[int] = []
        self.used: set[tuple[int, int, int, int]] = set()

    def allowed(self, max_turn: int) -> list[int]:
        """The directions from here that turn by at most ``max_turn`` (in 45° steps) and
        stay inside the frame."""
        out = []
        for c in range(8):
            dx, dy = CHAIN_VECTORS[c]
            if abs(_turn(self.code, c)) <= max_turn and _inside(self.x + dx, self.y + dy, self.hi):
                out.append(c)
        return out

    def fresh(self, cands: list[int]) -> list[int]:
        """Those of ``cands`` along edges not yet run along; all of them if none is."""
        x, y = self.x, self.y
        new = [c for c in cands
               if _edge(x, y, x + CHAIN_VECTORS[c][0], y + CHAIN_VECTORS[c][1]) not in self.used]
        return new or cands

    def move(self, c: int) -> None:
        """One step in direction ``c``."""
        dx, dy = CHAIN_VECTORS[c]
        self.used.add(_edge(self.x, self.y, self.x + dx, self.y + dy))
        self.x, self.y, self.code = self.x + int(dx), self.y + int(dy), c
        self.pts.append((self.x, self.y))
        self.codes.append(c)

    def wander(self, rng: np.random.Generator, random_moves: float) -> None:
        """One step of the walk: straight on or a random turn, reflected at the border,
        onto an unused edge where there is one."""
        want = self.code
        if rng.random() < random_moves:
            want = (self.code + int(rng.choice(_TURNS))) % 8
        dx, dy = CHAIN_VECTORS[want]
        if not _inside(self.x + dx, self.y + dy, self.hi):
            want = self._reflected(want, rng)
        cands = self.fresh([want] + [c for c in self.allowed(4) if c != want
                                     and abs(_turn(self.code, c)) < 4])
        if want not in cands:
            want = min(cands, key=lambda c: abs(_turn(self.code, c)))
        self.move(want)

    def _reflected(self, want: int, rng: np.random.Generator) -> int:
        """The direction ``want`` (which leaves the frame) mirrored at the border, or,
        where the mirror image reverses or still leaves, the allowed direction with the
        smallest turn (a random one among equals)."""
        dx, dy = CHAIN_VECTORS[want]
        x, y, hi = self.x, self.y, self.hi
        # the mirror: negate the offending components
        mx = -dx if not 0 <= x + dx <= hi[0] else dx
        my = -dy if not 0 <= y + dy <= hi[1] else dy
        mirrored = int(np.flatnonzero((CHAIN_VECTORS == (mx, my)).all(axis=1))[0])
        if _inside(x + mx, y + my, hi) and abs(_turn(self.code, mirrored)) < 4:
            return mirrored
        cands = self.allowed(3) or self.allowed(4)
        best = min(abs(_turn(self.code, c)) for c in cands)
        ties = [c for c in cands if abs(_turn(self.code, c)) == best]
        return ties[int(rng.integers(len(ties)))]

    def home(self, limit: int) -> None:
        """Steps back to the start (module docstring), at most ``limit`` of them."""
        x0, y0 = self.pts[0]
        first = self.codes[0] if self.codes else self.code
        for tries in range(limit):
            if (self.x, self.y) == (x0, y0) and len(self.codes) >= 3:
                return
            sharp = 2 if tries < limit // 2 else 3  # in cramped grids allow 135° too
            cands = self.allowed(sharp) or self.allowed(3)
            self.move(min(cands, key=lambda c: self._homing_score(c, x0, y0, first)))
        raise GeometryError("the closed lattice walk could not return to its start")

    def _homing_score(self, c: int, x0: int, y0: int, first: int
                      ) -> tuple[float, int, bool, int]:
        """Smaller is better: nearer the start, arriving close to the first departure,
        on an unused edge, turning less."""
        nx, ny = self.x + CHAIN_VECTORS[c][0], self.y + CHAIN_VECTORS[c][1]
        d = float(np.hypot(nx - x0, ny - y0))
        late = abs(_turn(c, first)) if d == 0.0 else 0
        return (d, late, _edge(self.x, self.y, nx, ny) in self.used, abs(_turn(self.code, c)))


def lattice_walk(
    width: int,
    height: int,
    steps: int,
    seed: int | np.random.Generator,
    *,
    random_moves: float = 0.2,
    closed: bool = False,
    start: tuple[int, int] | None = None,
) -> LatticeWalk:
    """The seeded walk of the module docstring.

    Args:
        width, height: the grid in cells (≥ 2 each).
        steps: steps before stopping (open) or homing (closed).
        seed: a seed or a ``numpy.random.Generator``.
        random_moves: probability of a random turn at each step.
        start: the first cell (i, j); default the middle cell.

    Raises:
        GeometryError: on a grid too small, a start outside it, or a walk that
            cannot home.
    """
    if width < 2 or height < 2:
        raise GeometryError("a lattice walk needs a grid of at least 2 × 2 cells")
    if not 0.0 <= random_moves <= 1.0:
        raise GeometryError(f"random_moves must lie in [0, 1], got {random_moves}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    hi = (width - 1, height - 1)
    x, y = start if start is not None else (width // 2, height // 2)
    if not _inside(x, y, hi):
        raise GeometryError(f"start {(x, y)} lies outside the cells 0..{hi}")
    walker = _Walker(x, y, int(rng.integers(8)), hi)
    for _ in range(steps):
        walker.wander(rng, random_moves)
    if closed:
        walker.home(8 * (width + height) + 64)
    return LatticeWalk(np.array(walker.pts, dtype=np.int64),
                       np.array(walker.codes, dtype=np.uint8), closed)


def lattice_curve(
    width: int,
    height: int,
    steps: int,
    seed: int | np.random.Generator,
    *,
    random_moves: float = 0.2,
    closed: bool = False,
    start: tuple[int, int] | None = None,
    spacing: float = DEFAULT_SPACING,
) -> SampledCurve:
    """The walk of :func:`lattice_walk` smoothed into a G2 curve (cell units)."""
    walk = lattice_walk(width, height, steps, seed, random_moves=random_moves, closed=closed,
                        start=start)
    pts = walk.points.astype(np.float64) + 0.5
    if closed:
        pts = pts[:-1]
    return bspline_curve(pts, 3, closed=closed, spacing=spacing)
