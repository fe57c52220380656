"""The grid genotype: a p × q grid and its breaks (docs/DESIGN.md §2)."""

from __future__ import annotations

from typing import Annotated, Literal, NoReturn

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

__all__ = ["MAX_GRID_SIZE", "Break", "GridGenotype"]

#: Largest width or height of a grid: the engine's own limit, which the command line
#: accepts (a 2000 × 2000 grid traces in seconds). The service keeps a smaller one of
#: its own, ``CELTIC_MAX_GRID_SIZE`` (service/grid_limit.py).
MAX_GRID_SIZE = 2000

Coordinate = Annotated[int, Field(ge=0, le=2 * MAX_GRID_SIZE)]


class Break(BaseModel):
    """A mirror placed at an internal site, in doubled coordinates.

    ``mirror`` is ``"h"`` (horizontal mirror line) or ``"v"`` (vertical); when
    omitted the break lies along its edge: ``"h"`` on a horizontal edge (Y even),
    ``"v"`` on a vertical one.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    at: tuple[Coordinate, Coordinate] = Field(description="site (X, Y) in doubled coordinates")
    mirror: Literal["h", "v"] | None = Field(default=None, description="mirror kind")

    @property
    def kind(self) -> str:
        """The mirror kind, with the default applied."""
        if self.mirror is not None:
            return self.mirror
        return "h" if self.at[1] % 2 == 0 else "v"


class GridGenotype(BaseModel):
    """``{"width": p, "height": q, "breaks": [...]}``: p columns, q rows of cells."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    width: int = Field(ge=1, le=MAX_GRID_SIZE, description="columns of cells")
    height: int = Field(ge=1, le=MAX_GRID_SIZE, description="rows of cells")
    breaks: list[Break] = Field(
        default_factory=list,
        max_length=2 * MAX_GRID_SIZE * MAX_GRID_SIZE,
        description="mirrors at internal sites",
    )

    @field_validator("breaks")
    @classmethod
    def _sites_are_internal_and_distinct(
        cls, breaks: list[Break], info: ValidationInfo
    ) -> list[Break]:
        # Runs after width and height (field order); if either failed, their own
        # errors are reported and the sites cannot be checked.
        if "width" not in info.data or "height" not in info.data:
            return breaks
        width, height = info.data["width"], info.data["height"]
        seen: set[tuple[int, int]] = set()
        p2, q2 = 2 * width, 2 * height
        for i, b in enumerate(breaks):
            x, y = b.at
            if (x + y) % 2 == 0:
                _refuse(i, b, "not_a_site", "{at} is not a site: X + Y must be odd")
            if x > p2 or y > q2:
                _refuse(i, b, "outside_grid",
                        f"{{at}} is outside the {width} × {height} grid "
                        f"(0 ≤ X ≤ {p2}, 0 ≤ Y ≤ {q2})")
            if x in (0, p2) or y in (0, q2):
                _refuse(i, b, "on_border", "{at} is on the border: breaks go on internal sites")
            if (x, y) in seen:
                _refuse(i, b, "duplicate", "{at} is a duplicate break")
            seen.add((x, y))
        return breaks


def _refuse(index: int, bad: Break, kind: str, message: str) -> NoReturn:
    """Refuse break ``index`` with the error located at its site (``breaks/<index>/at``),
    not at the whole list: a ValidationError raised in a validator keeps its location,
    below the field's."""
    at = list(bad.at)
    error = PydanticCustomError(f"break_{kind}", message, {"at": f"[{at[0]}, {at[1]}]"})
    raise ValidationError.from_exception_data(
        "GridGenotype", [InitErrorDetails(type=error, loc=(index, "at"), input=at)])
