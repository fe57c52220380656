"""Forms: zoomorphs and plants as line art along a skeleton (seed §3, Figure 5).

:class:`Form` is the engine side of :class:`schemas.form.FormGenotype`:
anatomy (:class:`engine.elements.lines.Line`\\ s), the symmetry's length,
segmentation (rigid / stretch intervals covering ``[0, L]``) and pivots.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import ValidationError

from schemas.form import FormGenotype

from .lines import ElementError, Line, line_from_dict, line_to_dict

__all__ = ["Form", "FormSegment", "Pivot", "form_from_dict", "form_to_dict"]


@dataclass(frozen=True)
class FormSegment:
    """``[start, end]`` of the symmetry, ``rigid`` or ``stretch``."""

    start: float
    end: float
    kind: str
    name: str | None = None

    @property
    def length(self) -> float:
        return self.end - self.start


@dataclass(frozen=True)
class Pivot:
    """Arc length and angle range (degrees) where a part may turn."""

    s: float
    min_angle: float
    max_angle: float
    name: str | None = None


@dataclass(frozen=True, eq=False)
class Form:
    """A form: ``length`` of its symmetry, ``lines``, ``segments``, ``pivots``."""

    name: str
    length: float
    lines: tuple[Line, ...]
    segments: tuple[FormSegment, ...]
    pivots: tuple[Pivot, ...] = ()
    description: str = ""

    @property
    def rigid_length(self) -> float:
        return float(sum(g.length for g in self.segments if g.kind == "rigid"))

    @property
    def stretch_length(self) -> float:
        return float(sum(g.length for g in self.segments if g.kind == "stretch"))

    @property
    def bounds(self) -> np.ndarray:
        """(k + 1,) arc lengths of the segment boundaries, 0 … L."""
        return np.array([self.segments[0].start, *(g.end for g in self.segments)])

    def segment(self, name: str) -> FormSegment:
        """The segment called ``name``."""
        for g in self.segments:
            if g.name == name:
                return g
        raise ElementError(f"form {self.name!r} has no segment named {name!r}")


def _validation_message(exc: ValidationError) -> str:
    err = exc.errors()[0]
    where = ".".join(str(p) for p in err.get("loc", ())) or "form"
    return f"{where}: {err.get('msg', 'invalid')}"


def form_from_dict(doc: Mapping[str, Any] | FormGenotype | Form) -> Form:
    """A :class:`Form` from its JSON genotype, validated by :class:`FormGenotype`.

    Raises:
        ElementError: naming the field and the rule broken.
    """
    if isinstance(doc, Form):
        return doc
    if not isinstance(doc, FormGenotype):
        try:
            doc = FormGenotype.model_validate(doc)
        except ValidationError as exc:
            raise ElementError(_validation_message(exc)) from None
    g = doc.model_dump()
    return Form(
        name=g["name"],
        length=float(g["symmetry"]["length"]),
        lines=tuple(line_from_dict(ln) for ln in g["lines"]),
        segments=tuple(FormSegment(x["start"], x["end"], x["kind"], x.get("name"))
                       for x in g["segments"]),
        pivots=tuple(Pivot(p["s"], p["min_angle"], p["max_angle"], p.get("name"))
                     for p in g["pivots"]),
        description=g.get("description", ""),
    )


def form_to_dict(form: Form, decimals: int = 5) -> dict[str, Any]:
    """The JSON genotype of ``form``."""
    def seg(g: FormSegment) -> dict[str, Any]:
        out = {"start": g.start, "end": g.end, "kind": g.kind}
        return out | ({"name": g.name} if g.name else {})

    def piv(p: Pivot) -> dict[str, Any]:
        out = {"s": p.s, "min_angle": p.min_angle, "max_angle": p.max_angle}
        return out | ({"name": p.name} if p.name else {})

    return {
        "name": form.name,
        "description": form.description,
        "symmetry": {"length": form.length},
        "lines": [line_to_dict(ln, decimals) for ln in form.lines],
        "segments": [seg(g) for g in form.segments],
        "pivots": [piv(p) for p in form.pivots],
    }
