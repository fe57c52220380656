"""Freeman chain codes on the Moore neighbourhood (docs/DESIGN.md §1).

Code 0 is east and codes go counter-clockwise in steps of 45°: 1 north-east,
2 north, ... 7 south-east. On a square grid in doubled coordinates the
lattice-gas particle always moves diagonally, so grid cords use the odd codes
only; the even codes belong to irregular grids and lattice walks.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CHAIN_VECTORS", "chain_code", "turn_between"]

#: (8, 2) int array: the unit Moore step of each chain code, y up.
CHAIN_VECTORS = np.array(
    [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)], dtype=np.int64
)

# Lookup from (dx+1, dy+1) to the chain code; -1 marks the zero step.
_CODE_OF = np.full((3, 3), -1, dtype=np.int64)
_CODE_OF[CHAIN_VECTORS[:, 0] + 1, CHAIN_VECTORS[:, 1] + 1] = np.arange(8)


def chain_code(steps: np.ndarray) -> np.ndarray:
    """Chain codes of Moore steps.

    Args:
        steps: (N, 2) integer array of steps with components in {-1, 0, 1}
            (doubled-coordinate steps of a grid cord are (±1, ±1)).

    Returns:
        (N,) uint8 array of codes 0..7.
    """
    steps = np.asarray(steps, dtype=np.int64).reshape(-1, 2)
    codes = _CODE_OF[steps[:, 0] + 1, steps[:, 1] + 1]
    if np.any(codes < 0):
        raise ValueError("a zero step has no chain code")
    return codes.astype(np.uint8)


def turn_between(code_in: np.ndarray, code_out: np.ndarray) -> np.ndarray:
    """Signed turn from one chain code to the next, in units of 45°.

    Returns values in -3..4 (4 is a reversal), positive counter-clockwise.
    """
    d = (np.asarray(code_out, dtype=np.int64) - np.asarray(code_in, dtype=np.int64)) % 8
    return np.where(d > 4, d - 8, d).astype(np.int8)
