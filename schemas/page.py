"""The one shape of every listing: ``{data, count, next}``."""

from __future__ import annotations

from typing import Generic, TypeVar

from pydantic import BaseModel, Field

__all__ = ["Page"]

T = TypeVar("T")


class Page(BaseModel, Generic[T]):
    """One page of a listing; pass ``next`` back as ``cursor`` for the following one."""

    data: list[T]
    count: int = Field(ge=0, description="how many items match the filters in all "
                       "(on every page, not only this one)")
    next: str | None = Field(description="cursor of the next page, null on the last")
