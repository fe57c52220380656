"""Evolution job specs (issue 5, docs/DESIGN.md §5).

A job evolves a population of genotypes of one kind. The spec names the kind,
where the first population comes from (stored ids in ``initial`` and/or random
individuals grown from ``init``), the sizes, the variation operators and their
rates, the fitness terms and their weights, the algorithm and the seed::

    {"kind": "designs", "population": 20, "generations": 5, "seed": 1,
     "init": {"grid": {"width": 6, "height": 6}},
     "fitness": {"single_cord": 1.0, "curvature": 1.0, "grid_fit": 1.0}}

Same spec and seed, same result, bit for bit.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal
from uuid import UUID

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

__all__ = [
    "FITNESS_TERMS",
    "MAX_GENERATIONS",
    "MAX_POPULATION",
    "MAX_WORK",
    "EvolutionKind",
    "Init",
    "JobSpec",
    "Operators",
]

#: Largest population (μ) and offspring count (λ).
MAX_POPULATION = 500
#: Most generations in one job.
MAX_GENERATIONS = 1000
#: Largest population × generations × genes: the work one job may ask for.
MAX_WORK = 20_000_000

EvolutionKind = Literal["designs", "guide-curves", "sleeves", "forms", "compositions"]

#: Every fitness term a spec may weigh, with what it measures (see
#: ``engine/evolution/terms`` for the definitions). Each term's score is in (0, 1],
#: 1 at best; the weighted mean of the scores is the fitness.
FITNESS_TERMS: dict[str, str] = {
    "grid_fit": "endpoint and tangent error at sites, clearance from breaks and border, "
                "proportional fill of the cells",
    "endpoint": "endpoint and tangent error at the sites (part of grid_fit)",
    "clearance": "clearance of the bands from break lines and the border (part of grid_fit)",
    "fill": "proportional fill of the cells by the bands (part of grid_fit)",
    "curvature": "bending energy, smoothness and minimum radius together",
    "bending_energy": "∫κ² ds per unit length",
    "smoothness": "∫(dκ/ds)² ds per unit length",
    "min_radius": "smallest radius of curvature against half the cord width",
    "single_cord": "one cord (eternity): the number of cords beyond one",
    "symmetry": "mirror and rotational symmetry of the break pattern or the shape",
    "solvable": "the crossings alternate without conflict",
    "coverage": "share of the frame's cells that a band passes through",
    "novelty": "distance to the nearest other individuals of the population",
    "designer": "the designer's ratings (interactive jobs)",
}

Weight = Annotated[float, Field(ge=0.0, le=1000.0, allow_inf_nan=False)]


class Operators(BaseModel):
    """Variation and selection, shaped like DEAP's ``eaMuPlusLambda``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    crossover: Literal["one_point", "two_point", "uniform"] = "two_point"
    cxpb: float = Field(default=0.5, ge=0.0, le=1.0, description="probability of crossover")
    mutpb: float = Field(default=0.4, ge=0.0, le=1.0, description="probability of mutation")
    indpb: float = Field(default=0.1, ge=0.0, le=1.0,
                         description="probability that mutation changes each gene")
    eta: float = Field(default=20.0, gt=0.0, le=200.0,
                       description="crowding of polynomial bounded mutation (large: small steps)")
    tournament: int = Field(default=3, ge=2, le=50, description="tournament size")

    @model_validator(mode="after")
    def _rates_add_up(self) -> Operators:
        # varOr chooses crossover, mutation or reproduction per offspring.
        if self.cxpb + self.mutpb > 1.0:
            raise ValueError(f"cxpb + mutpb = {self.cxpb + self.mutpb:.3f} must be at most 1")
        return self


class Init(BaseModel):
    """How random individuals are grown. Fields not used by the kind are ignored;
    unknown ones are refused.

    designs: ``grid`` (width, height), ``style`` (fixed style fields), ``break_density``.
    guide-curves, sleeves, forms, compositions: ``template`` (a document of the kind:
    its numbers evolve, its structure stays); ``frame`` for guide curves.
    ``spread`` is how far (relative to each gene's range) random individuals stray
    from the template.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    grid: dict[str, Any] | None = None
    style: dict[str, Any] | None = None
    break_density: float = Field(default=0.15, ge=0.0, le=1.0)
    template: dict[str, Any] | None = None
    frame: tuple[float, float] | None = Field(
        default=None, description="width and height (cells) the curves should fit in")
    spread: float = Field(default=0.5, ge=0.0, le=1.0)
    fill_target: float = Field(default=0.7, gt=0.0, le=1.0,
                               description="share of the cells the bands should cover")


class JobSpec(BaseModel):
    """An evolution job (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: EvolutionKind
    population: int = Field(default=20, ge=2, le=MAX_POPULATION, description="μ")
    offspring: int | None = Field(default=None, ge=1, le=MAX_POPULATION,
                                  description="λ; the population size when omitted")
    generations: int = Field(default=10, ge=0, le=MAX_GENERATIONS)
    seed: int = Field(default=0, ge=0, le=2**32 - 1)
    initial: list[UUID] = Field(default_factory=list, max_length=MAX_POPULATION,
                                description="ids of stored genotypes in the first population")
    init: Init = Field(default_factory=Init)
    operators: Operators = Field(default_factory=Operators)
    fitness: dict[str, Weight] = Field(default_factory=lambda: {"grid_fit": 1.0,
                                                                 "curvature": 1.0})
    algorithm: Literal["mu_plus_lambda", "nsga2"] = "mu_plus_lambda"
    hall_of_fame: int = Field(default=10, ge=1, le=100)
    interactive: bool = Field(default=False,
                              description="wait for the designer's choice between generations")
    name: str | None = Field(default=None, max_length=200)

    @field_validator("fitness")
    @classmethod
    def _known_terms(cls, terms: dict[str, float]) -> dict[str, float]:
        if not terms:
            raise ValueError("fitness: name at least one term")
        unknown = sorted(set(terms) - set(FITNESS_TERMS))
        if unknown:
            raise ValueError(f"fitness: unknown term {unknown[0]!r}; known terms: "
                             f"{', '.join(sorted(FITNESS_TERMS))}")
        if not any(w > 0 for w in terms.values()):
            raise ValueError("fitness: at least one weight must be positive")
        return terms

    @model_validator(mode="after")
    def _population_has_a_source(self) -> JobSpec:
        if self.kind == "designs" and not self.initial and self.init.grid is None:
            raise ValueError("init.grid: a designs job without initial ids needs "
                             "init.grid {width, height}")
        if self.kind != "designs" and not self.initial and self.init.template is None:
            raise ValueError(f"init.template: a {self.kind} job without initial ids needs "
                             "a template document")
        return self

    @property
    def mu(self) -> int:
        return self.population

    @property
    def lambda_(self) -> int:
        return self.offspring if self.offspring is not None else self.population
