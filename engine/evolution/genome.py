"""Genomes: a genotype document as a flat list of genes, and back.

DEAP's operators work on sequences, so every individual of a job is a list of
numbers laid out by one :class:`Layout`: each gene has a place in the document
(a JSON path), a range, and whether it is a choice (an integer) or a real.
Crossover swaps genes position by position and mutation keeps every gene in
its range, so a child always decodes into a document of the same shape; the
few rules that tie genes together (the style's "corners fit in a cell", a
form's ``end > start``) are restored by each layout's ``repair``.

One layout per job: it is made from the first individual (or the spec's
``init``) and every other individual must have the same shape.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from engine.errors import CelticError

__all__ = ["Gene", "GenomeError", "Layout", "Path"]

#: Where a gene lives in its document: keys and list indices from the root.
Path = tuple[str | int, ...]


class GenomeError(CelticError):
    """A document does not fit the job's layout, or has nothing to evolve."""


@dataclass(frozen=True)
class Gene:
    """One evolvable number: ``low ≤ value ≤ high``; ``choice`` genes are integers,
    and a real gene with a ``step`` takes only multiples of it from ``low``."""

    path: Path
    low: float
    high: float
    choice: bool = False
    step: float | None = None

    def clip(self, value: float) -> float:
        v = min(max(float(value), self.low), self.high)
        if self.choice:
            return float(round(v))
        if self.step is not None:
            v = min(self.low + round((v - self.low) / self.step) * self.step, self.high)
            return round(v, 9)
        return v


def get_path(doc: Any, path: Path) -> Any:
    for key in path:
        doc = doc[key]
    return doc


def set_path(doc: Any, path: Path, value: Any) -> None:
    for key in path[:-1]:
        doc = doc[key]
    doc[path[-1]] = value


@dataclass(frozen=True, eq=False)
class Layout:
    """Genes of one document shape, with encode/decode and the shape's repair.

    Attributes:
        template: the document every decoded genome starts from (deep-copied).
        genes: the genes, in genome order.
        kind: the engine's name of the documents' kind (:data:`engine.kinds.KINDS`),
            which their evaluation is asked for.
        to_doc: writes a genome into a copy of the template (default: each gene at its path).
        from_doc: reads a genome from a document of this shape (default: each path).
        repair: restores rules between genes, in place on a decoded document.
        signature: what documents of this shape share (checked by :meth:`encode`).
        normalize: the kind's canonical form of a document (defaults filled in), applied
            before encoding so stored documents that omit defaults still fit.
    """

    template: dict[str, Any]
    genes: tuple[Gene, ...]
    kind: str
    to_doc: Callable[[Layout, Sequence[float]], dict[str, Any]] | None = None
    from_doc: Callable[[Layout, dict[str, Any]], list[float]] | None = None
    repair: Callable[[dict[str, Any]], None] | None = None
    signature: Callable[[dict[str, Any]], Any] = field(default=lambda doc: None)
    normalize: Callable[[dict[str, Any]], dict[str, Any]] = field(default=lambda doc: doc)

    def __post_init__(self) -> None:
        if not self.genes:
            raise GenomeError("nothing to evolve: the document has no evolvable numbers")

    def __len__(self) -> int:
        return len(self.genes)

    @property
    def low(self) -> list[float]:
        return [g.low for g in self.genes]

    @property
    def high(self) -> list[float]:
        return [g.high for g in self.genes]

    @property
    def choice_mask(self) -> np.ndarray:
        return np.array([g.choice for g in self.genes], dtype=bool)

    def clip(self, genome: Sequence[float]) -> list[float]:
        return [g.clip(v) for g, v in zip(self.genes, genome, strict=True)]

    def encode(self, doc: dict[str, Any]) -> list[float]:
        """The genome of ``doc``. Raises :class:`GenomeError` when its shape differs."""
        try:
            doc = self.normalize(doc)
        except ValueError as exc:  # a pydantic ValidationError
            raise GenomeError(f"not a valid document: {str(exc).splitlines()[0]}") from exc
        if self.signature(doc) != self.signature(self.template):
            raise GenomeError(f"the document's shape {self.signature(doc)} differs from the "
                              f"job's {self.signature(self.template)}")
        try:
            raw = (self.from_doc(self, doc) if self.from_doc is not None
                   else [get_path(doc, g.path) for g in self.genes])
        except (KeyError, IndexError, TypeError) as exc:
            raise GenomeError(f"the document lacks a gene of the job's layout: {exc}") from exc
        return self.clip(raw)

    def decode(self, genome: Sequence[float]) -> dict[str, Any]:
        """The document of ``genome`` (genes clipped to their ranges, then repaired)."""
        genome = self.clip(genome)
        if self.to_doc is not None:
            doc = self.to_doc(self, genome)
        else:
            doc = copy.deepcopy(self.template)
            for g, v in zip(self.genes, genome, strict=True):
                set_path(doc, g.path, int(v) if g.choice else _tidy(v))
        if self.repair is not None:
            self.repair(doc)
        return doc

    def random(self, rng: np.random.Generator, spread: float) -> list[float]:
        """A random genome near the template: each real gene moved by up to
        ``spread`` of its range, each choice gene redrawn with probability ``spread``."""
        base = self.encode(self.template)
        out = []
        for g, v in zip(self.genes, base, strict=True):
            if g.choice:
                out.append(float(rng.integers(int(g.low), int(g.high) + 1))
                           if rng.random() < spread else v)
            else:
                out.append(v + (rng.random() * 2.0 - 1.0) * spread * (g.high - g.low))
        return self.clip(out)


def _tidy(v: float) -> float:
    # Twelve significant digits: documents stay short and their JSON stable.
    return float(f"{v:.12g}") if math.isfinite(v) else v
