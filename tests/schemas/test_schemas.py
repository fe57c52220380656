"""Genotype validation: clear messages naming the field and the limit."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from schemas import DesignGenotype, GridGenotype, Style


def _error(doc: dict) -> str:
    with pytest.raises(ValidationError) as info:
        DesignGenotype.model_validate(doc)
    return str(info.value)


def test_valid_design_round_trips() -> None:
    doc = {"grid": {"width": 6, "height": 4, "breaks": [{"at": [3, 2]}, {"at": [6, 3],
                                                                          "mirror": "h"}]}}
    design = DesignGenotype.model_validate(doc)
    assert design.grid.breaks[0].kind == "h" and design.grid.breaks[1].kind == "h"
    assert DesignGenotype.model_validate_json(design.model_dump_json()) == design
    assert design.style == Style()


def test_default_mirror_lies_along_the_edge() -> None:
    grid = GridGenotype.model_validate({"width": 3, "height": 3, "breaks": [{"at": [3, 2]},
                                                                            {"at": [2, 3]}]})
    assert [b.kind for b in grid.breaks] == ["h", "v"]


@pytest.mark.parametrize(
    ("grid", "expected"),
    [
        ({"width": 0, "height": 3}, "grid.width"),
        ({"width": 3, "height": 2001}, "less than or equal to 2000"),  # the engine's limit
        ({"width": 3, "height": 3, "breaks": [{"at": [2, 2]}]}, "not a site"),
        ({"width": 3, "height": 3, "breaks": [{"at": [9, 2]}]}, "outside the 3 × 3 grid"),
        ({"width": 3, "height": 3, "breaks": [{"at": [0, 3]}]}, "on the border"),
        ({"width": 3, "height": 3, "breaks": [{"at": [3, 6]}]}, "on the border"),
        ({"width": 3, "height": 3, "breaks": [{"at": [3, 2]}, {"at": [3, 2]}]}, "duplicate"),
        ({"width": 3, "height": 3, "breaks": [{"at": [3, 2], "mirror": "d"}]}, "'h' or 'v'"),
        ({"width": 3, "height": 3, "colour": "red"}, "Extra inputs are not permitted"),
        ({"width": 3, "height": 3, "breaks": [{"at": [3, 2], "x": 1}]}, "breaks.0.x"),
    ],
)
def test_bad_grids_are_refused_with_a_clear_message(grid: dict, expected: str) -> None:
    assert expected in _error({"grid": grid})


def test_breaks_name_their_index() -> None:
    # The error sits at the break's site, not at the whole list of breaks.
    with pytest.raises(ValidationError) as info:
        DesignGenotype.model_validate({"grid": {"width": 3, "height": 3, "breaks": [
            {"at": [3, 2]}, {"at": [4, 4]}]}})
    [error] = info.value.errors(include_input=False)
    assert error["loc"] == ("grid", "breaks", 1, "at")
    assert error["msg"] == "[4, 4] is not a site: X + Y must be odd"


@pytest.mark.parametrize(
    ("style", "expected"),
    [
        ({"cord_width": 0.9}, "style.cord_width"),
        ({"palette": []}, "style.palette"),
        ({"outline": "red"}, "style.outline"),
        ({"palette": ["#12345g"]}, "style.palette.0"),
        ({"corner": "square"}, "'rounded' or 'pointed'"),
        ({"cord_width": 0.42, "gap": 0.1}, "too wide for the cells"),
    ],
)
def test_bad_styles_are_refused(style: dict, expected: str) -> None:
    assert expected in _error({"grid": {"width": 2, "height": 2}, "style": style})
