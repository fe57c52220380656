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
