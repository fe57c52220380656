"""The lattice-gas particle, walked literally one step at a time.

This is the executable definition of a trace: pure Python, no arrays, easy to
read and slow. The tests hold :func:`engine.tracer.trace` to it on random
grids, and ``bench/`` measures the fast tracer against it. It follows the same
conventions (start at each unused mirror junction in (Y, X) order, leave by the
arm of lower chain code), so the two must agree exactly.
"""

from __future__ import annotations

from engine.grid import Grid

__all__ = ["trace_naive"]

_CODE = {(1, 1): 1, (-1, 1): 3, (-1, -1): 5, (1, -1): 7}


def _mirror(grid: Grid, x: int, y: int) -> str | None:
    """The mirror at a site, None at a crossing."""
    if y in (0, 2 * grid.height):
        return "h"
    if x in (0, 2 * grid.width):
        return "v"
    return grid.breaks.get((x, y))


def _reflect(kind: str, dx: int, dy: int) -> tuple[int, int]:
    return (-dx, dy) if kind == "v" else (dx, -dy)


def trace_naive(grid: Grid) -> list[tuple[list[tuple[int, int]], list[int]]]:
    """Every cord as (sites visited, chain code of each step)."""
    mirrors = [
        (x, y)
        for y in range(2 * grid.height + 1)
        for x in range(2 * grid.width + 1)
        if (x + y) % 2 == 1 and _mirror(grid, x, y) is not None
    ]
    used: set[tuple[int, int, int, int]] = set()  # (site, arm) pairs already walked
    cords = []
    for x0, y0 in mirrors:
        kind = _mirror(grid, x0, y0)
        assert kind is not None
        pairs = [((1, 1), (-1, 1)), ((1, -1), (-1, -1))] if kind == "h" else [
            ((1, 1), (1, -1)), ((-1, 1), (-1, -1))]
        for a, b in pairs:
            arms = sorted((a, b), key=_CODE.__getitem__)
            inside = all(0 <= x0 + dx <= 2 * grid.width and 0 <= y0 + dy <= 2 * grid.height
                         for dx, dy in arms)
            if not inside or (x0, y0, *arms[0]) in used:
                continue
            sites, codes = [], []
            x, y, (dx, dy) = x0, y0, arms[0]
            while True:
                used.add((x, y, dx, dy))
                sites.append((x, y))
                codes.append(_CODE[(dx, dy)])
                x, y = x + dx, y + dy
                used.add((x, y, -dx, -dy))
                here = _mirror(grid, x, y)
                if here is not None:
                    dx, dy = _reflect(here, dx, dy)
                if (x, y) == (x0, y0) and (dx, dy) == arms[0]:
                    break
            cords.append((sites, codes))
    return cords
