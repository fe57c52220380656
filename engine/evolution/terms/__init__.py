"""Fitness terms (issue 5): each a documented function of geometry with a known value
on simple cases. A term is a *cost* ≥ 0, 0 at best; :func:`score` maps it to
(0, 1] and the fitness is the weighted mean of the scores."""

from .curves import bending_energy, curvature_cost, min_radius_cost, smoothness
from .grid_fit import clearance_cost, endpoint_cost, fill_cost, site_errors
from .pattern import break_symmetry, coverage, shape_symmetry, single_cord_cost
from .population import novelty, novelty_cost

__all__ = [
    "bending_energy",
    "break_symmetry",
    "clearance_cost",
    "coverage",
    "curvature_cost",
    "endpoint_cost",
    "fill_cost",
    "min_radius_cost",
    "novelty",
    "novelty_cost",
    "score",
    "shape_symmetry",
    "single_cord_cost",
    "site_errors",
    "smoothness",
]


def score(cost: float) -> float:
    """The score of a cost: 1 / (1 + cost), in (0, 1]; 1 for a perfect 0."""
    return 1.0 / (1.0 + max(0.0, float(cost)))
