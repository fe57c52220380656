"""Composition documents shared by the composition tests: serpents on lattice-gas guides."""

from __future__ import annotations

from engine.elements import builtin_form
from engine.elements.form import form_to_dict

SERPENT = form_to_dict(builtin_form("serpent"))


def snake(guide: dict, scale: float = 0.55, **kw) -> dict:
    """The built-in serpent posed on ``guide``."""
    return {"type": "form", "form": SERPENT, "guide": guide, "scale": scale, **kw}


def lattice(seed: int) -> dict:
    """A seeded lattice-gas walk of 12 steps on a 6 × 6 grid, its start chosen by the seed."""
    return {"type": "lattice", "width": 6, "height": 6, "steps": 12, "seed": seed,
            "random_moves": 0.35, "start": [1 + (seed * 3) % 5, 1 + (seed * 5) % 5]}


#: Three serpents on open lattice guides, crossing each other and themselves.
TANGLE = {"elements": [snake(lattice(s)) for s in (4, 7, 13)]}

#: An open polyline whose crossings with itself come in the order X Y X Y along it:
#: between its two passes of X it meets Y once, so it has no alternating solution on
#: its own — a tangle.
SELF_TANGLE = [[0, 0], [4, 0], [4, 3], [1, 3], [1, -1], [3, -1], [3, 1.5]]
#: A plain 2 × 2 knot (two cords in [0.24, 1.76]²): solvable on its own.
PLAIN_DESIGN = {"type": "design", "design": {"grid": {"width": 2, "height": 2}}}


def self_tangle(offset: tuple[float, float] = (0.0, 0.0)) -> dict:
    """The tangle as a guide element moved by ``offset`` (at (1, 1) it crosses the knot)."""
    return {"type": "guide", "offset": list(offset),
            "guide": {"type": "polyline", "points": SELF_TANGLE, "smoothing": 0.0}}
