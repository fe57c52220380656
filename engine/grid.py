"""Rectangular grids with breaks, in the doubled coordinates of docs/DESIGN.md §2.

A p × q grid has p columns and q rows of unit cells. Sites are the midpoints of
cell edges, addressed as integer pairs ``(X, Y)`` with ``X + Y`` odd,
``0 ≤ X ≤ 2p`` and ``0 ≤ Y ≤ 2q``. Internal sites are crossings unless a break
(a mirror) is placed there; border sites are mirrors: ``'h'`` at the bottom and
top, ``'v'`` at the left and right.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from engine.errors import GridError

__all__ = ["CROSSING", "MIRROR_H", "MIRROR_V", "NOT_A_SITE", "BreakMap", "Grid", "default_mirror"]

#: Codes of :meth:`Grid.site_kinds`.
NOT_A_SITE, CROSSING, MIRROR_H, MIRROR_V = 0, 1, 2, 3
_KIND_CODE = {"h": MIRROR_H, "v": MIRROR_V}


def default_mirror(x: int, y: int) -> str:
    """The mirror of a break given without a kind: along its edge."""
    return "h" if y % 2 == 0 else "v"


class BreakMap(Mapping[tuple[int, int], str]):
    """The breaks of a grid, site ``(X, Y)`` → ``'h'`` / ``'v'``, backed by its arrays.

    Read-only. Its length and truth need no dictionary; lookups build one on first
    use — so a grid made from arrays (a 300 × 300 grid has 18 000 breaks at 10 %)
    is traced without a Python object per break.
    """

    def __init__(self, xy: np.ndarray, code: np.ndarray) -> None:
        self.xy, self.code = xy, code
        self._dict: dict[tuple[int, int], str] | None = None

    def _lookup(self) -> dict[tuple[int, int], str]:
        if self._dict is None:
            names = np.where(self.code == MIRROR_H, "h", "v").tolist()
            self._dict = dict(zip(map(tuple, self.xy.tolist()), names, strict=True))
        return self._dict

    def __getitem__(self, site: tuple[int, int]) -> str:
        return self._lookup()[site]

    def __iter__(self):
        return iter(self._lookup())

    def __len__(self) -> int:
        return int(self.xy.shape[0])

    def __repr__(self) -> str:
        return f"BreakMap({self._lookup()!r})"


@dataclass(frozen=True)
class Grid:
    """A p × q grid and the mirrors placed at its internal sites.

    Attributes:
        width: p, the number of columns of cells (≥ 1).
        height: q, the number of rows of cells (≥ 1).
        breaks: internal site ``(X, Y)`` → mirror kind ``'h'`` or ``'v'`` (given as
            any mapping; kept as a :class:`BreakMap` in (X, Y) order).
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
        if isinstance(self.breaks, BreakMap):  # from :meth:`from_arrays`: checked there
            xy, code = self.breaks.xy, self.breaks.code
        else:
            items = list(self.breaks.items())
            xy = np.array([k for k, _ in items], dtype=np.int64).reshape(-1, 2)
            names = np.array([v for _, v in items], dtype=object)
            code = np.zeros(len(items), dtype=np.int8)
            for name, value in _KIND_CODE.items():
                code[names == name] = value
            if np.any(code == 0):
                n = int(np.argmax(code == 0))
                raise GridError(f"unknown mirror kind {names[n]!r} at ({xy[n, 0]}, {xy[n, 1]}): "
                                "use 'h' or 'v'")
            xy, code = self._checked(xy, code)
            object.__setattr__(self, "breaks", BreakMap(xy, code))
        object.__setattr__(self, "_break_xy", xy)
        object.__setattr__(self, "_break_kind", code)

    def _checked(self, xy: np.ndarray, code: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The breaks sorted by (X, Y), after refusing non-sites, border sites and
        duplicates (array operations; the first offender is named)."""
        p2, q2 = 2 * self.width, 2 * self.height
        x, y = xy[:, 0], xy[:, 1]
        bad = ((x + y) % 2 == 0) | (x <= 0) | (x >= p2) | (y <= 0) | (y >= q2)
        if bad.any():
            n = int(np.argmax(bad))
            self.check_internal_site(int(x[n]), int(y[n]))  # raises, naming the rule broken
        key = x * (q2 + 1) + y  # (X, Y) order in one key: a single sort, not a lexsort
        order = np.argsort(key)
        xy, code = xy[order], code[order]
        same = key[order[1:]] == key[order[:-1]]
        if same.any():
            n = int(np.argmax(same))
            raise GridError(f"duplicate break at ({xy[n, 0]}, {xy[n, 1]})")
        return xy, code

    @classmethod
    def from_arrays(cls, width: int, height: int, xy: np.ndarray,
                    kinds: np.ndarray | None = None) -> Grid:
        """A grid from an (n, 2) integer array of break sites and, optionally, (n,)
        kind codes (``MIRROR_H`` / ``MIRROR_V``; default: along each site's edge).

        Checked with array operations, like any grid; duplicates are refused.
        """
        xy = np.asarray(xy, dtype=np.int64).reshape(-1, 2)
        if kinds is None:
            code = np.where(xy[:, 1] % 2 == 0, MIRROR_H, MIRROR_V).astype(np.int8)
        else:
            code = np.asarray(kinds, dtype=np.int8).reshape(-1)
            if code.shape[0] != xy.shape[0] or np.any((code != MIRROR_H) & (code != MIRROR_V)):
                raise GridError("kinds must give MIRROR_H or MIRROR_V for every break site")
        shell = cls(width, height)  # validates the size
        xy, code = shell._checked(xy, code)
        return cls(width, height, BreakMap(xy, code))

    @classmethod
    def with_breaks(
        cls, width: int, height: int, breaks: Iterable[tuple[int, int] | tuple[int, int, str]] = ()
    ) -> Grid:
        """Build a grid from ``(X, Y)`` or ``(X, Y, kind)`` tuples; duplicates are refused."""
        rows = list(breaks)
        try:  # all plain (X, Y) pairs: one conversion in C
            pairs = np.asarray(rows, dtype=np.int64)
        except (TypeError, ValueError):  # some name their kind
            pairs = None
        if pairs is not None and pairs.ndim == 2 and pairs.shape[1] == 2:
            return cls.from_arrays(width, height, pairs)
        xy = np.array([(int(b[0]), int(b[1])) for b in rows], dtype=np.int64).reshape(-1, 2)
        code = np.where(xy[:, 1] % 2 == 0, MIRROR_H, MIRROR_V).astype(np.int8)
        for n, b in enumerate(rows):
            if len(b) > 2:
                kind = b[2]
                if kind not in _KIND_CODE:
                    raise GridError(f"unknown mirror kind {kind!r} at ({xy[n, 0]}, {xy[n, 1]}): "
                                    "use 'h' or 'v'")
                code[n] = _KIND_CODE[kind]
        return cls.from_arrays(width, height, xy, code)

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
        order = np.argsort(y * (p2 + 1) + x)  # (Y, X); one key, unique per site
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
