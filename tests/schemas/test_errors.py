"""How validation errors are told: JSON pointers (RFC 6901) and the validators' own words."""

from __future__ import annotations

import pytest
from pydantic import BaseModel, ValidationError, field_validator

from schemas.errors import error_line, error_message, json_pointer


@pytest.mark.parametrize(("loc", "pointer"), [
    ((), ""),
    (("genotype", "grid", "breaks", 0, "at"), "/genotype/grid/breaks/0/at"),
    (("ratings", "a/b"), "/ratings/a~1b"),
    (("m~n",), "/m~0n"),
    (("~1",), "/~01"),  # escaped in the order RFC 6901 §3 gives: ~ first
    (("",), "/"),
])
def test_locations_are_json_pointers(loc: tuple, pointer: str) -> None:
    assert json_pointer(loc) == pointer


class _Checked(BaseModel):
    n: int

    @field_validator("n")
    @classmethod
    def _small(cls, n: int) -> int:
        if n > 9:
            raise ValueError("n must be a single digit")
        assert n >= 0, "n must not be negative"
        return n


@pytest.mark.parametrize(("n", "message"), [
    (10, "n must be a single digit"), (-1, "n must not be negative")])
def test_messages_are_the_validators_own(n: int, message: str) -> None:
    with pytest.raises(ValidationError) as info:
        _Checked.model_validate({"n": n})
    [error] = info.value.errors()
    # (pytest's assertion rewriting adds its explanation after an assert's message)
    assert error["msg"].startswith(("Value error, ", "Assertion failed, "))
    assert error_message(error).startswith(message)
    assert error_line(error).startswith(f"/n: {message}")


def test_an_error_of_the_whole_document_is_named() -> None:
    error = {"loc": (), "msg": "Value error, no elements"}
    assert error_line(error, "composition") == "composition: no elements"
