"""Variation with DEAP's operators on a layout's genomes, keeping lineage.

Crossover is DEAP's ``cxOnePoint`` / ``cxTwoPoint`` / ``cxUniform`` on the whole
genome (genes swap place for place, so each stays in its range). Mutation is
``mutPolynomialBounded`` on the real genes (it never leaves their bounds) and
``mutUniformInt`` on the choice genes. Offspring are produced as DEAP's
``varOr`` does — each one by crossover, mutation or reproduction — but each
child records its parents and the operator that made it.

DEAP draws from the global :mod:`random`; the loop restores that generator's
state before calling here and saves it after (see :mod:`.loop`).
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass

from deap import tools

from schemas.evolution import Operators

from .genome import Layout

__all__ = ["Child", "crossover", "mutate", "vary"]


@dataclass(frozen=True)
class Child:
    """A new genome and how it came about."""

    genome: list[float]
    parents: tuple[str, ...]
    operator: str  # "crossover", "mutation" or "reproduction"


def crossover(a: Sequence[float], b: Sequence[float], how: str, indpb: float
              ) -> tuple[list[float], list[float]]:
    """Two children of ``a`` and ``b`` (DEAP's operators, on copies)."""
    x, y = list(a), list(b)
    if len(x) < 2:
        return x, y
    if how == "one_point":
        tools.cxOnePoint(x, y)
    elif how == "two_point":
        tools.cxTwoPoint(x, y)
    else:
        tools.cxUniform(x, y, indpb=max(indpb, 0.5))
    return x, y


def mutate(genome: Sequence[float], layout: Layout, ops: Operators) -> list[float]:
    """A mutant of ``genome``: bounded polynomial mutation of the reals, uniform
    redraws of the choices, each gene with probability ``ops.indpb``."""
    g = list(genome)
    mask = layout.choice_mask
    real = [i for i, c in enumerate(mask) if not c]
    choice = [i for i, c in enumerate(mask) if c]
    if real:
        part = [g[i] for i in real]
        tools.mutPolynomialBounded(part, eta=ops.eta, low=[layout.genes[i].low for i in real],
                                   up=[layout.genes[i].high for i in real], indpb=ops.indpb)
        for i, v in zip(real, part, strict=True):
            g[i] = v
    if choice:
        part = [int(g[i]) for i in choice]
        tools.mutUniformInt(part, low=[int(layout.genes[i].low) for i in choice],
                            up=[int(layout.genes[i].high) for i in choice], indpb=ops.indpb)
        for i, v in zip(choice, part, strict=True):
            g[i] = float(v)
    return layout.clip(g)


def vary(parents: Sequence[tuple[str, Sequence[float]]], count: int, layout: Layout,
         ops: Operators) -> list[Child]:
    """``count`` children of ``(key, genome)`` parents, as DEAP's ``varOr``."""
    out: list[Child] = []
    for _ in range(count):
        op = random.random()
        if op < ops.cxpb and len(parents) >= 2:
            (ka, ga), (kb, gb) = random.sample(list(parents), 2)
            x, _ = crossover(ga, gb, ops.crossover, ops.indpb)
            out.append(Child(x, (ka, kb), "crossover"))
        elif op < ops.cxpb + ops.mutpb:
            k, g = random.choice(list(parents))
            out.append(Child(mutate(g, layout, ops), (k,), "mutation"))
        else:
            k, g = random.choice(list(parents))
            out.append(Child(list(g), (k,), "reproduction"))
    return out
