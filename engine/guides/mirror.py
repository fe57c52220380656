"""Mirror-curve guide curves: one cord of a knotwork design (seed §2).

The design, traced and solved (:func:`engine.knotwork.build`), gives its cords'
curves; the guide curve *is* one cord's smooth G2 curve, unchanged (closed, at
the assembly's own spacing).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

if TYPE_CHECKING:
    from engine.knotwork import Knotwork

__all__ = ["mirror_curve"]


def mirror_curve(knot: Knotwork, cord: int) -> SampledCurve:
    """The curve of cord ``cord`` of the design ``knot``.

    Raises:
        GeometryError: when the design has no such cord.
    """
    curves = knot.curves
    if not 0 <= cord < len(curves):
        raise GeometryError(f"cord: the design has {len(curves)} cord(s), no cord {cord}")
    return curves[cord].curve
