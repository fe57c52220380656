"""PD codes of solved knot diagrams, in the KnotInfo / SnapPy convention (docs/DESIGN.md §2).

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

__all__ = ["pd_array", "pd_code"]

#: [code of o, code of u]: whether the cross product o × u of the two Moore steps is > 0.
_O_CROSS_U_POSITIVE = (CHAIN_VECTORS[:, None, 0] * CHAIN_VECTORS[None, :, 1]
                       - CHAIN_VECTORS[:, None, 1] * CHAIN_VECTORS[None, :, 0]) > 0


def pd_code(trace: Trace, solution: CrossingSolution) -> list[tuple[int, int, int, int]]:
    """The PD code as one 4-tuple per crossing, as spherogram and SnapPy read it.

    For big grids keep :func:`pd_array`: a 1000 × 1000 grid has two million crossings.
    """
    return [tuple(row) for row in pd_array(trace, solution).tolist()]


def pd_array(trace: Trace, solution: CrossingSolution) -> np.ndarray:
    """The PD code of a traced and solved grid, as an array.

    Args:
        trace: the traced grid.
        solution: its crossing states (as from :func:`engine.grid_crossings.solve_grid`).

    Returns:
        (n, 4) int32, one row ``(a, b, c, d)`` per crossing, in crossing order;
        (0, 4) when nothing crosses.
    """
    n_pass = int(trace.pass_cord.shape[0])
    if n_pass == 0:
        return np.zeros((0, 4), dtype=np.int32)
    # int32 throughout (labels are at most 2n): half the memory traffic of int64.
    cord = trace.pass_cord.astype(np.int32, copy=False)
    counts = np.bincount(cord, minlength=len(trace.cords)).astype(np.int32)
    start = np.cumsum(counts, dtype=np.int32) - counts
    # Passes are numbered consecutively along each component, so the edge leaving
    # pass p gets label p + 1 and the edge entering it the previous pass's label
    # (the first pass of a component: its last pass's).
    out_label = np.arange(1, n_pass + 1, dtype=np.int32)
    in_label = out_label - 1
    firsts = start[counts > 0]
    in_label[firsts] = firsts + counts[counts > 0]

    chain = np.concatenate([c.chain for c in trace.cords])
    lengths = np.array([c.length for c in trace.cords], dtype=np.int64)
    step = (np.cumsum(lengths) - lengths)[cord] + trace.pass_position
    code = chain[step]  # the pass's direction through the site, as a chain code

    pair = trace.crossing_pass
    first_above = solution.above[pair[:, 0]]
    under = np.where(first_above, pair[:, 1], pair[:, 0])
    over = np.where(first_above, pair[:, 0], pair[:, 1])
    # Counter-clockwise after the incoming under arm (pointing along −u) comes
    # the arm in direction J(−u) = (u_y, −u_x): the outgoing over arm when o × u > 0,
    # looked up per pair of chain codes rather than computed on (n, 2) vectors.
    out_over_next = _O_CROSS_U_POSITIVE[code[over], code[under]]
    out = np.empty((pair.shape[0], 4), dtype=np.int32)
    out[:, 0], out[:, 2] = in_label[under], out_label[under]
    over_out, over_in = out_label[over], in_label[over]
    out[:, 1] = np.where(out_over_next, over_out, over_in)
    out[:, 3] = np.where(out_over_next, over_in, over_out)
    return out
