"""Rectangular grids with breaks, in the doubled coordinates of DESIGN.md §2.

A p × q grid has p columns and q rows of unit cells. Sites are the midpoints of
cell edges, addressed as integer pairs ``(X, Y)`` with ``X + Y`` odd,
``0 ≤ X ≤ 2p`` and ``0 ≤ Y ≤ 2q``. Internal sites are crossings unless a break
(a mirror) is placed there; border sites are mirrors: ``'h'`` at the bottom and
top, ``'v'`` at the left and right.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from engine.errors import GridError

__all__ = ["CROSSING", "MIRROR_H", "MIRROR_V", "NOT_A_SITE", "Grid", "default_mirror"]

#: Codes of :meth:`Grid.site_kinds`.
NOT_A_SITE, CROSSING, MIRROR_H, MIRROR_V = 0, 1, 2, 3
_KIND_CODE = {"h": MIRROR_H, "v": MIRROR_V}


def default_mirror(x: int, y: int) -> str:
    """The mirror of a break given without a kind: along its edge."""
    return "h" if y % 2 == 0 else "v"


@dataclass(frozen=True)
class Grid:
    """A p × q grid and the mirrors placed at its internal sites.

    Attributes:
        width: p, the number of columns of cells (≥ 1).
        height: q, the number of rows of cells (≥ 1).
        breaks: internal site ``(X, Y)`` → mirror kind ``'h'`` or ``'v'``.
    """

    width: int
    height: int
    breaks: Mapping[tuple[int, int], str] = field(default_factory=dict)
    #: The breaks as arrays, sorted by (X, Y): X, Y (int64) and kind codes (int8).
    _break_xy: np.ndarray = field(init=False, repr=False, compare=False)
    _break_kind: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise GridError(f"grid size must be at least 1 × 1, got {self.width} × {self.height}")
        # Checked with array operations: a 300 × 300 grid has 18 000 breaks at 10 %.
        items = list(self.breaks.items())
        xy = np.array([k for k, _ in items], dtype=np.int64).reshape(-1, 2)
        kinds = [v for _, v in items]
        unknown = set(kinds) - set(_KIND_CODE)
        if unknown:
            n = next(i for i, k in enumerate(kinds) if k in unknown)
            raise GridError(f"unknown mirror kind {kinds[n]!r} at ({xy[n, 0]}, {xy[n, 1]}): "
                            "use 'h' or 'v'")
        p2, q2 = 2 * self.width, 2 * self.height
        x, y = xy[:, 0], xy[:, 1]
        bad = ((x + y) % 2 == 0) | (x <= 0) | (x >= p2) | (y <= 0) | (y >= q2)
        if bad.any():
            n = int(np.argmax(bad))
            self.check_internal_site(int(x[n]), int(y[n]))  # raises, naming the rule broken
        order = np.lexsort((y, x))
        xy = xy[order]
        code = np.array([_KIND_CODE[kinds[i]] for i in order.tolist()], dtype=np.int8)
        clean = dict(zip(map(tuple, xy.tolist()), (kinds[i] for i in order.tolist()),
                         strict=True))
        object.__setattr__(self, "breaks", MappingProxyType(clean))
        object.__setattr__(self, "_break_xy", xy)
        object.__setattr__(self, "_break_kind", code)

    @classmethod
    def with_breaks(
        cls, width: int, height: int, breaks: Iterable[tuple[int, int] | tuple[int, int, str]] = ()
    ) -> Grid:
        """Build a grid from ``(X, Y)`` or ``(X, Y, kind)`` tuples; duplicates are refused."""
        mirrors: dict[tuple[int, int], str] = {}
        for b in breaks:
            x, y = int(b[0]), int(b[1])
            kind = b[2] if len(b) > 2 else default_mirror(x, y)  # type: ignore[misc]
            if (x, y) in mirrors:
                raise GridError(f"duplicate break at ({x}, {y})")
            mirrors[(x, y)] = kind
        return cls(width, height, mirrors)

    def check_internal_site(self, x: int, y: int) -> None:
        """Raise :class:`GridError` unless ``(X, Y)`` is an internal site of this grid."""
        if (x + y) % 2 == 0:
            raise GridError(f"({x}, {y}) is not a site: X + Y must be odd")
        if not (0 <= x <= 2 * self.width and 0 <= y <= 2 * self.height):
            raise GridError(
                f"site ({x}, {y}) is outside the {self.width} × {self.height} grid "
                f"(0 ≤ X ≤ {2 * self.width}, 0 ≤ Y ≤ {2 * self.height})"
            )
        if x in (0, 2 * self.width) or y in (0, 2 * self.height):
            raise GridError(f"site ({x}, {y}) is on the border: breaks go on internal sites")

    @property
    def crossing_count_plain(self) -> int:
        """Crossings of the plain grid: 2pq − p − q."""
        p, q = self.width, self.height
        return 2 * p * q - p - q

    def mirror_sites(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every mirror — border sites and breaks — sorted by (Y, X).

        Returns:
            ``(xs, ys, kinds)``: int64 coordinates and int8 kind codes
            (``MIRROR_H`` / ``MIRROR_V``), without building the full site array.
        """
        p2, q2 = 2 * self.width, 2 * self.height
        odd_x = np.arange(1, p2, 2)
        odd_y = np.arange(1, q2, 2)
        xs = [odd_x, odd_x, np.zeros_like(odd_y), np.full_like(odd_y, p2)]
        ys = [np.zeros_like(odd_x), np.full_like(odd_x, q2), odd_y, odd_y]
        ks = [np.full(odd_x.shape, MIRROR_H)] * 2 + [np.full(odd_y.shape, MIRROR_V)] * 2
        if self.breaks:
            xs.append(self._break_xy[:, 0])
            ys.append(self._break_xy[:, 1])
            ks.append(self._break_kind)
        x, y, k = np.concatenate(xs), np.concatenate(ys), np.concatenate(ks).astype(np.int8)
        order = np.lexsort((x, y))
        return x[order], y[order], k[order]

    def crossing_mask(self) -> np.ndarray:
        """(2p+1, 2q+1) bool array indexed ``[X, Y]``: True at the crossings."""
        p2, q2 = 2 * self.width, 2 * self.height
        mask = np.zeros((p2 + 1, q2 + 1), dtype=bool)
        mask[2:p2:2, 1:q2:2] = True  # internal vertical edges
        mask[1:p2:2, 2:q2:2] = True  # internal horizontal edges
        mask[self._break_xy[:, 0], self._break_xy[:, 1]] = False
        return mask

    def site_kinds(self) -> np.ndarray:
        """(2p+1, 2q+1) int8 array indexed ``[X, Y]``: the kind code of every lattice point.

        ``NOT_A_SITE`` where ``X + Y`` is even, ``CROSSING`` at plain internal sites,
        ``MIRROR_H`` / ``MIRROR_V`` at breaks and on the border.
        """
        p2, q2 = 2 * self.width, 2 * self.height
        xs, ys = np.meshgrid(np.arange(p2 + 1), np.arange(q2 + 1), indexing="ij")
        kinds = np.where((xs + ys) % 2 == 1, CROSSING, NOT_A_SITE).astype(np.int8)
        kinds[:, 0] = np.where(kinds[:, 0] != NOT_A_SITE, MIRROR_H, NOT_A_SITE)
        kinds[:, q2] = np.where(kinds[:, q2] != NOT_A_SITE, MIRROR_H, NOT_A_SITE)
        kinds[0, :] = np.where(kinds[0, :] != NOT_A_SITE, MIRROR_V, NOT_A_SITE)
        kinds[p2, :] = np.where(kinds[p2, :] != NOT_A_SITE, MIRROR_V, NOT_A_SITE)
        kinds[self._break_xy[:, 0], self._break_xy[:, 1]] = self._break_kind
        return kinds
