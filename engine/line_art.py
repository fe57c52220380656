"""Sleeves and forms, the line-art kinds, end to end: genotype → element → summary, picture.

The facade for the sleeve and form kinds, as :mod:`engine.knotwork` is for designs:
a validated genotype becomes an engine :class:`~engine.elements.sleeve.Sleeve` or
:class:`~engine.elements.form.Form` through :mod:`engine.adapters.from_schemas`,
which the element code then fits, poses and draws.
"""

from __future__ import annotations

from typing import Any

from engine.adapters import from_schemas
from schemas.form import FormGenotype
from schemas.sleeve import SleeveGenotype

__all__ = ["check_form", "check_sleeve", "form_info", "form_png", "form_svg", "sleeve_info",
           "sleeve_png", "sleeve_svg"]


def _element_info(element: Any, length: float, segments: Any, pivots: int) -> dict[str, Any]:
    rigid = sum(s.end - s.start for s in segments if s.kind == "rigid")
    stretch = sum(s.end - s.start for s in segments if s.kind == "stretch")
    ext = sum(1 for ln in element.lines if ln.exterior)
    return {
        "name": element.name, "length": float(length), "lines": len(element.lines),
        "exterior": ext, "interior": len(element.lines) - ext,
        "rigid_length": float(rigid), "stretch_length": float(stretch), "pivots": pivots,
    }


def check_sleeve(sleeve: SleeveGenotype) -> None:
    """Raises an engine error for a sleeve whose lines cannot be built."""
    from_schemas.sleeve(sleeve)


def sleeve_info(sleeve: SleeveGenotype) -> dict[str, Any]:
    """The ``/info`` summary of a sleeve (its length is one cell segment)."""
    return _element_info(from_schemas.sleeve(sleeve), 1.0, (), 0)


def sleeve_svg(sleeve: SleeveGenotype) -> str:
    """The sleeve fitted along a gentle S-curve, as line art."""
    from engine.elements.render import render_sleeve_svg

    return render_sleeve_svg(from_schemas.sleeve(sleeve))


def sleeve_png(sleeve: SleeveGenotype, size: int) -> bytes:
    """:func:`sleeve_svg` as a PNG ``size`` pixels on its longer side."""
    from engine.render import render_png

    return render_png(sleeve_svg(sleeve), size)


def check_form(form: FormGenotype) -> None:
    """Raises an engine error for a form whose lines cannot be built."""
    from_schemas.form(form)


def form_info(form: FormGenotype) -> dict[str, Any]:
    """The ``/info`` summary of a form: lines, rigid and stretch lengths, pivots."""
    f = from_schemas.form(form)
    return _element_info(f, f.length, f.segments, len(f.pivots))


def form_svg(form: FormGenotype) -> str:
    """The form posed on its symmetry as drawn (else a gentle S-curve), as line art."""
    from engine.elements.render import render_form_svg

    return render_form_svg(from_schemas.form(form))


def form_png(form: FormGenotype, size: int) -> bytes:
    """:func:`form_svg` as a PNG ``size`` pixels on its longer side."""
    from engine.render import render_png

    return render_png(form_svg(form), size)
