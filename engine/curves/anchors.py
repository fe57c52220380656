"""Anchor classes of the site visits of grid cords (see :mod:`engine.curves.segments`).

A crossing visit is ``CROSS``. A mirror visit's class counts its neighbouring
visits that are mirrors turning the same way — 0: ``SINGLE`` (an isolated
bounce, or one of an S-bend), 1: ``END`` (one end of a corner chain), 2:
``CHAIN`` (inside a chain: a 270° end loop, a free loop). A ``SINGLE`` next to
a mirror turning the other way runs along a corridor between parallel walls:
``WALL`` (curve sweetening, see :mod:`engine.curves.segments`). In the pointed
style a bounce between two crossings is a ``TIP``, unless the cell it bounces
into is cut by a perpendicular break reaching the cell centre.
"""

from __future__ import annotations

import numpy as np

from engine.chain import CHAIN_VECTORS
from engine.curves.segments import CROSS, END, SINGLE, TIP, WALL, WALL_END
from engine.grid import MIRROR_H, MIRROR_V, NOT_A_SITE, Grid

__all__ = ["anchor_classes", "blocked_tips", "cyclic_neighbours"]


def cyclic_neighbours(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(prev, next, starts) global indices, cyclic within each cord of the given sizes."""
    n = int(sizes.sum())
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    idx = np.arange(n, dtype=np.int64)
    first = np.repeat(starts, sizes)
    last = first + np.repeat(sizes, sizes) - 1
    nxt = np.where(idx == last, first, idx + 1)
    prv = np.where(idx == first, last, idx - 1)
    return prv, nxt, starts


def anchor_classes(
    turns: np.ndarray,
    crossing: np.ndarray,
    prv: np.ndarray,
    nxt: np.ndarray,
    pointed: bool,
    no_tip: np.ndarray | None = None,
    wall_ends: bool = True,
) -> np.ndarray:
    """Anchor class of every site visit (``CROSS`` … ``WALL_END``).

    A mirror's class counts its neighbouring visits that are mirrors turning the
    same way; a mirror without such neighbours but beside one turning the other
    way is a ``WALL``; the end of a corner chain beside one is a ``WALL_END`` when
    ``wall_ends`` (the style can turn the corner into the corridor's middle); in
    the pointed style a bounce between two crossings becomes a ``TIP`` unless
    ``no_tip`` (an (n,) bool mask) forbids it there.
    """
    sign = np.sign(turns.astype(np.int64))
    mirror = ~crossing
    same_prev = mirror[prv] & (sign[prv] == sign)
    same_next = mirror[nxt] & (sign[nxt] == sign)
    cls = np.where(mirror, SINGLE + same_prev.astype(np.int64) + same_next, CROSS)
    # Consecutive mirrors turning opposite ways are parallel, half a cell apart.
    other_prev = mirror[prv] & (sign[prv] == -sign)
    other_next = mirror[nxt] & (sign[nxt] == -sign)
    beside_wall = other_prev | other_next
    # The end of a corner chain joins a corridor too, where the style can turn it
    # into the corridor's middle.
    cls = np.where((cls == SINGLE) & beside_wall, WALL, cls)
    cls = np.where((cls == END) & beside_wall & wall_ends, WALL_END, cls)
    if pointed:
        # Only bounces between two true crossings: a tip next to another mirror
        # (an S-bend) would need a radius well below w/2, so those stay rounded.
        tip = (cls == SINGLE) & crossing[prv] & crossing[nxt]
        if no_tip is not None:
            tip &= ~no_tip
        cls = np.where(tip, TIP, cls)
    return cls


def blocked_tips(grid: Grid, sites2: np.ndarray, chain: np.ndarray, prv: np.ndarray) -> np.ndarray:
    """Mirror visits facing, across their cell, a break perpendicular to their mirror
    or a mirror parallel to it.

    Args:
        grid: the traced grid.
        sites2: (n,) doubled-coordinate sites of the visits.
        chain: (n,) chain code of the step leaving each visit.
        prv: (n,) index of the previous visit of the same cord.

    A perpendicular break reaches the cell centre, ½ from the mirror line: a
    pointed tip (``h_tip`` ≈ 0.32 from the line by default) would come closer to
    it than w/2. A parallel mirror (a break or the border) one cell across makes
    the cell a corridor a cell wide with a cord bouncing off each wall, back to
    back: their centre lines are 1 − 2h apart, and a tip ``tip_length`` further
    in would run the bands into each other.
    """
    d_in = CHAIN_VECTORS[chain[prv]]
    d_out = CHAIN_VECTORS[chain]
    perp = d_out - d_in  # (0, ±2) at an 'h' mirror, (±2, 0) at a 'v' one
    opp = sites2 + perp
    kinds = grid.site_kinds()
    ok = (opp[:, 0] >= 0) & (opp[:, 0] < kinds.shape[0]) & (opp[:, 1] >= 0)
    ok &= opp[:, 1] < kinds.shape[1]
    opp = np.where(ok[:, None], opp, 0)
    k_opp = np.where(ok, kinds[opp[:, 0], opp[:, 1]], NOT_A_SITE)
    mirror_opp = (k_opp == MIRROR_V) | (k_opp == MIRROR_H)
    return mirror_opp & np.any(perp != 0, axis=1)
