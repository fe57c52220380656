"""Mirror-curve guide curves: one cord of a knotwork design (seed §2).

The inline design is traced and assembled by :func:`engine.knotwork.build`; the
guide curve *is* that cord's smooth G2 curve, unchanged (closed, at the
assembly's own spacing). A design referenced by id must be resolved by the
caller (the service) into a :class:`schemas.design.DesignGenotype` first.
"""

from __future__ import annotations

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from schemas.design import DesignGenotype

__all__ = ["mirror_curve"]


def mirror_curve(design: DesignGenotype, cord: int) -> SampledCurve:
    """The curve of cord ``cord`` of ``design``.

    Raises:
        GeometryError: when the design has no such cord.
    """
    from engine.knotwork import build  # deferred: knotwork pulls in the renderer

    curves = build(design).curves
    if not 0 <= cord < len(curves):
        raise GeometryError(f"cord: the design has {len(curves)} cord(s), no cord {cord}")
    return curves[cord].curve
