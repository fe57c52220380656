"""Population terms: novelty against the rest of the population.

``novelty`` — for each genome, the mean distance to its ``k`` nearest others,
genes scaled to [0, 1] by their ranges and distances divided by √genes, so it
lies in [0, 1]. Its cost is 1/novelty − 1, so its score *is* the novelty: a
population of clones scores 0 (floored at 1e-6), one spread over the corners of
the gene box scores near 1.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["novelty", "novelty_cost"]


def novelty(genomes: Sequence[Sequence[float]], low: Sequence[float], high: Sequence[float],
            k: int = 3) -> np.ndarray:
    """(n,) novelty of each genome among the others."""
    g = np.asarray(genomes, dtype=np.float64)
    n = len(g)
    if n < 2:
        return np.ones(n)
    lo, hi = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    span = np.where(hi > lo, hi - lo, 1.0)
    z = (g - lo) / span / np.sqrt(g.shape[1])
    k = min(k, n - 1)
    d, _ = cKDTree(z).query(z, k=k + 1)
    # Column 0 is the point itself (distance 0) — unless duplicates tie with it,
    # which is exactly the case where dropping one zero is still right.
    return d[:, 1:].mean(axis=1)


def novelty_cost(value: float) -> float:
    """1/novelty − 1: its score 1 / (1 + cost) is the novelty itself."""
    return 1.0 / max(float(value), 1e-6) - 1.0
