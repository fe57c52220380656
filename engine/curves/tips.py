"""Pointed tips of a cord: where its band comes to a point (pointed corner style).

The curve builder finds the tips (isolated bounces in the pointed style) and
the renderer sharpens the band's outline there (:mod:`engine.render.tips`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Tips", "tip_point"]


@dataclass(frozen=True, eq=False)
class Tips:
    """The tips of one cord.

    Attributes:
        s: (k,) arc lengths of the tips' apexes on the centre line.
        point: (k, 2) the point the band's outer outline reaches
            (:func:`tip_point`).
        normal: (k, 2) unit normal of the mirror line, pointing towards the cord.
    """

    s: np.ndarray
    point: np.ndarray
    normal: np.ndarray

    @classmethod
    def none(cls) -> Tips:
        return cls(np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2)))

    def __len__(self) -> int:
        return int(self.s.shape[0])


def tip_point(mirror_point: np.ndarray, normal: np.ndarray, gap: float) -> np.ndarray:
    """Where the outline of a pointed tip comes to its point.

    As close to the mirror as a rounded outline comes: ``gap / 2`` from the
    mirror line, so two tips facing each other across a break are ``gap`` apart.

    Args:
        mirror_point: (..., 2) the mirror's site (cell units).
        normal: (..., 2) unit normal of the mirror line towards the cord.
    """
    return np.asarray(mirror_point) + 0.5 * gap * np.asarray(normal)
