"""Pydantic models: the genotype documents and the API payloads.

This floor imports neither ``engine`` nor ``service``.
"""

from schemas.design import DesignGenotype
from schemas.grid import MAX_GRID_SIZE, Break, GridGenotype
from schemas.style import Colour, Style

__all__ = ["MAX_GRID_SIZE", "Break", "Colour", "DesignGenotype", "GridGenotype", "Style"]
