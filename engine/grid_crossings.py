"""Crossing states of a traced grid: the general solver with the grid's phase.

On a grid every connected group of cords has two alternating solutions, mirror
images of each other. docs/DESIGN.md §2 fixes the phase by the checkerboard rule: at
a crossing on a vertical edge (X even) the strand running south-west ↔
north-east goes over, on a horizontal edge the other one. The rule alternates
along every cord whatever the breaks, so seeding each group's free bit with it
makes the general solver agree with it everywhere — which the tests check.
"""

from __future__ import annotations

import numpy as np

from engine.crossings import CrossingSolution, solve_passes
from engine.tracer import Trace

__all__ = ["checkerboard_above", "solve_grid"]


def checkerboard_above(trace: Trace) -> np.ndarray:
    """(m, 2) bool: the checkerboard state of strand j at crossing i (True = over)."""
    x_even = trace.crossing_sites[:, 0] % 2 == 0
    return np.stack([x_even, ~x_even], axis=1)


def solve_grid(trace: Trace, *, flip: bool = False) -> CrossingSolution:
    """Alternating crossing states of a grid, in the phase of docs/DESIGN.md §2.

    Args:
        trace: the traced grid.
        flip: give the mirror image (every state inverted).
    """
    n_cords = len(trace.cords)
    board = checkerboard_above(trace)
    # Each cord's preferred first state: the checkerboard state of its first pass.
    counts = np.bincount(trace.pass_cord, minlength=n_cords)
    first = (np.cumsum(counts) - counts)[counts > 0]
    prefer = np.ones(n_cords, dtype=bool)
    prefer[counts > 0] = board[trace.pass_crossing[first], trace.pass_strand[first]]
    solution = solve_passes(
        trace.pass_cord,
        trace.pass_crossing,
        np.ones(n_cords, dtype=bool),
        first_above=prefer,
        pairs=trace.crossing_pass,
    )
    return solution.flipped() if flip else solution
