"""The evolution job resource and the gallery (issue 5): what the API answers.

A job is accepted from a :class:`~schemas.evolution.JobSpec` and answered as a
:class:`JobPublic`; an interactive job waits for a :class:`Choice`; every
individual a job keeps is a stored genotype with a :class:`Lineage`, listed by
the gallery as :class:`GalleryItem`.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal
from uuid import UUID

from pydantic import BaseModel, ConfigDict, Field

from schemas.evolution import MAX_POPULATION, JobSpec
from schemas.page import Page

__all__ = [
    "Choice",
    "GalleryItem",
    "GalleryPage",
    "JobEvent",
    "JobProgress",
    "JobPublic",
    "JobResult",
    "JobStatus",
    "JobsPublic",
    "Lineage",
    "LogEntry",
]

JobStatus = Literal["queued", "running", "succeeded", "failed", "cancelled"]

Rating = Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)]


class Lineage(BaseModel):
    """Where an evolved individual came from."""

    key: str = Field(description="the individual's key in its run, e.g. g3-7")
    parents: list[UUID] = Field(description="genotype ids of its parents (none in generation 0)")
    operator: Literal["initial", "random", "crossover", "mutation", "reproduction"]
    scores: dict[str, float] = Field(description="fitness term → score in (0, 1], 1 best")
    costs: dict[str, float] = Field(default_factory=dict, description="fitness term → raw cost")


class TermStats(BaseModel):
    best: float
    mean: float


class LogEntry(BaseModel):
    """One generation of the logbook."""

    generation: int
    evaluations: int
    best: float
    mean: float
    std: float
    worst: float
    terms: dict[str, TermStats]


class JobEvent(BaseModel):
    """The data of one server-sent event of ``GET /v1/jobs/{id}/events`` (JSON).

    A ``generation`` event carries that generation's logbook entry; the
    ``awaiting_choice`` and ``end`` events only the job's state.
    """

    generation: int | None = None
    evaluations: int | None = None
    best: float | None = None
    mean: float | None = None
    std: float | None = None
    worst: float | None = None
    terms: dict[str, TermStats] | None = None
    status: JobStatus
    awaiting_choice: bool
    error: str | None


class JobProgress(BaseModel):
    """How far a job is."""

    generation: int | None = Field(description="the last stored generation; null before 0")
    generations: int
    evaluations: int
    best: float | None
    mean: float | None
    terms: dict[str, TermStats]
    logbook: list[LogEntry]


class JobResult(BaseModel):
    """A finished (or cancelled) job's individuals, as genotype ids."""

    hall_of_fame: list[UUID]
    population: list[UUID]
    pareto_front: list[UUID] | None


class JobPublic(BaseModel):
    """An evolution job."""

    id: UUID
    kind: str
    name: str | None
    status: JobStatus
    spec: JobSpec
    progress: JobProgress
    result: JobResult | None = Field(description="when the job has ended")
    awaiting_choice: bool = Field(description="an interactive job waiting for POST …/choice")
    population: list[UUID] | None = Field(
        description="genotype ids of the current population (what a choice may name)")
    cancel_requested: bool
    error: str | None
    timings: dict[str, Any]
    created_at: datetime
    updated_at: datetime
    started_at: datetime | None
    finished_at: datetime | None


class JobsPublic(Page[JobPublic]):
    """A page of jobs, newest first."""


class Choice(BaseModel):
    """The designer's guidance for an interactive job's next generation."""

    model_config = ConfigDict(extra="forbid")

    parents: list[UUID] = Field(default_factory=list, max_length=MAX_POPULATION,
                                description="genotype ids of the current population to breed from")
    ratings: dict[UUID, Rating] = Field(default_factory=dict, max_length=MAX_POPULATION,
                                        description="genotype id → rating in [0, 1]")


class GalleryItem(BaseModel):
    """A stored genotype, ready to show (evolved ones carry fitness and lineage)."""

    id: UUID
    kind: str
    name: str
    fitness: float | None
    scores: dict[str, float]
    generation: int | None
    job_id: UUID | None = Field(description="the evolution job that bred it, as on its document")
    parents: list[UUID]
    operator: str | None
    thumbnail_url: str
    thumbnail_2x_url: str = Field(description="a thumbnail twice as wide, for dense screens")
    render_url: str
    created_at: datetime


class GalleryPage(Page[GalleryItem]):
    """One page of the gallery."""
