"""PD codes of solved knot diagrams, in the KnotInfo / SnapPy convention (DESIGN.md §2).

Components are the cords that meet at least one crossing, in cord order. Edges
(arcs between consecutive crossing passes) are labelled 1..2n consecutively
along each component in its walking direction, the edge leaving pass k of a
component getting the label after the edge entering it. Each crossing
``(a, b, c, d)`` starts from the incoming under-strand ``a`` and lists the four
edges counter-clockwise (y up): ``c`` is the outgoing under-strand, ``b`` and
``d`` the over-strand's. ``spherogram.Link(pd)`` reads it directly.

Cords that cross nothing cannot appear in a PD code; they are the trace's free
loops, reported separately.
"""

from __future__ import annotations

import numpy as np

from engine.chain import CHAIN_VECTORS
from engine.crossings import CrossingSolution
from engine.tracer import Trace

__all__ = ["pd_code"]


def pd_code(trace: Trace, solution: CrossingSolution) -> list[tuple[int, int, int, int]]:
    """The PD code of a traced and solved grid.

    Args:
        trace: the traced grid.
        solution: its crossing states (as from :func:`engine.grid_crossings.solve_grid`).

    Returns:
        One 4-tuple per crossing, in crossing order; empty when nothing crosses.
    """
    n_pass = int(trace.pass_cord.shape[0])
    if n_pass == 0:
        return []
    counts = np.bincount(trace.pass_cord, minlength=len(trace.cords))
    start = np.cumsum(counts) - counts
    k = np.arange(n_pass) - start[trace.pass_cord]
    n = counts[trace.pass_cord]
    # Passes are numbered consecutively along each component, so the edge leaving
    # pass p gets label p + 1 and the edge entering it the previous pass's label.
    out_label = np.arange(1, n_pass + 1)
    in_label = np.where(k == 0, start[trace.pass_cord] + n, np.arange(n_pass))

    chain = np.concatenate([c.chain for c in trace.cords])
    lengths = np.array([c.length for c in trace.cords])
    step = (np.cumsum(lengths) - lengths)[trace.pass_cord] + trace.pass_position
    direction = CHAIN_VECTORS[chain[step]]  # the pass's direction through the site

    pair = trace.crossing_pass
    first_above = solution.above[pair[:, 0]]
    under = np.where(first_above, pair[:, 1], pair[:, 0])
    over = np.where(first_above, pair[:, 0], pair[:, 1])
    u, o = direction[under], direction[over]
    # Counter-clockwise after the incoming under arm (pointing along −u) comes
    # the arm in direction J(−u) = (u_y, −u_x).
    out_over_next = o[:, 0] * u[:, 1] - o[:, 1] * u[:, 0] > 0
    a, c = in_label[under], out_label[under]
    b = np.where(out_over_next, out_label[over], in_label[over])
    d = np.where(out_over_next, in_label[over], out_label[over])
    return [tuple(row) for row in np.stack([a, b, c, d], axis=1).tolist()]
