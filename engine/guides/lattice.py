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
    code = int(rng.integers(8))
    pts = [(x, y)]
    codes: list[int] = []
    used: set[tuple[int, int, int, int]] = set()

    def edge(ax: int, ay: int, bx: int, by: int) -> tuple[int, int, int, int]:
        return (ax, ay, bx, by) if (ax, ay) <= (bx, by) else (bx, by, ax, ay)

    def allowed(x: int, y: int, code: int, max_turn: int) -> list[int]:
        out = []
        for c in range(8):
            t = _turn(code, c)
            dx, dy = CHAIN_VECTORS[c]
            if abs(t) <= max_turn and _inside(x + dx, y + dy, hi):
                out.append(c)
        return out

    def fresh(x: int, y: int, cands: list[int]) -> list[int]:
        new = [c for c in cands
               if edge(x, y, x + CHAIN_VECTORS[c][0], y + CHAIN_VECTORS[c][1]) not in used]
        return new or cands

    def step(c: int) -> None:
        nonlocal x, y, code
        dx, dy = CHAIN_VECTORS[c]
        used.add(edge(x, y, x + dx, y + dy))
        x, y, code = x + int(dx), y + int(dy), c
        pts.append((x, y))
        codes.append(c)

    for _ in range(steps):
        want = code
        if rng.random() < random_moves:
            want = (code + int(rng.choice(_TURNS))) % 8
        dx, dy = CHAIN_VECTORS[want]
        if not _inside(x + dx, y + dy, hi):
            # the mirror: negate the offending components
            mx = -dx if not 0 <= x + dx <= hi[0] else dx
            my = -dy if not 0 <= y + dy <= hi[1] else dy
            mirrored = int(np.flatnonzero((CHAIN_VECTORS == (mx, my)).all(axis=1))[0])
            if _inside(x + mx, y + my, hi) and abs(_turn(code, mirrored)) < 4:
                want = mirrored
            else:
                cands = allowed(x, y, code, 3) or allowed(x, y, code, 4)
                best = min(abs(_turn(code, c)) for c in cands)
                ties = [c for c in cands if abs(_turn(code, c)) == best]
                want = ties[int(rng.integers(len(ties)))]
        cands = fresh(x, y, [want] + [c for c in allowed(x, y, code, 4) if c != want
                                      and abs(_turn(code, c)) < 4])
        if want not in cands:
            want = min(cands, key=lambda c: abs(_turn(code, c)))
        step(want)

    if closed:
        x0, y0 = pts[0]
        first = codes[0] if codes else code
        limit = 8 * (width + height) + 64
        for tries in range(limit):
            if (x, y) == (x0, y0) and len(codes) >= 3:
                break
            sharp = 2 if tries < limit // 2 else 3  # in cramped grids allow 135° too
            cands = allowed(x, y, code, sharp) or allowed(x, y, code, 3)

            def score(c: int) -> tuple[float, int, bool, int]:
                nx, ny = x + CHAIN_VECTORS[c][0], y + CHAIN_VECTORS[c][1]
                d = float(np.hypot(nx - x0, ny - y0))
                late = abs(_turn(c, first)) if d == 0.0 else 0
                return (d, late, edge(x, y, nx, ny) in used, abs(_turn(code, c)))

            step(min(cands, key=score))
        else:
            raise GeometryError("the closed lattice walk could not return to its start")
    return LatticeWalk(np.array(pts, dtype=np.int64), np.array(codes, dtype=np.uint8), closed)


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
