"""The bounds of an SVG import: every way a document can make the importer work.

A body is at most ``max_bytes`` (1 MB), but a megabyte can still ask for
unbounded work: 100,000 nested groups, a million ``z`` commands, points that
are projected onto every segment of a long skeleton, numbers whose squares
overflow. Each limit below is checked while the document is read, before the
work it bounds, and a refusal is an :class:`SvgImportError` whose message
names the limit and whose ``limit`` attribute is its value.

The values are far above what an editor writes for line art (Inkscape and
Illustrator nest a handful of groups, the built-in serpent exports 44
elements, 34 k points and a two-point skeleton), and low enough that the worst
accepted document imports in a few seconds on one core.
"""

from __future__ import annotations

from dataclasses import dataclass

from .lines import ElementError

__all__ = [
    "MAX_ATTRIBUTE_CHARS",
    "MAX_COORDINATE",
    "MAX_DEPTH",
    "MAX_ELEMENTS",
    "MAX_ELEMENT_POINTS",
    "MAX_PATH_COMMANDS",
    "MAX_PATH_DATA_CHARS",
    "MAX_POINTS",
    "MAX_PROJECTION_PAIRS",
    "MAX_TRANSFORMS",
    "Budget",
    "SvgImportError",
]


class SvgImportError(ElementError):
    """An SVG that cannot or may not be imported (names the problem).

    ``limit`` (from :class:`~engine.errors.CelticError`) is the broken limit's value
    when the refusal is about one of the limits below, else ``None``.
    """


#: Deepest nesting of elements, the root <svg> being level 1. Editors write ~10.
MAX_DEPTH = 64
#: Most elements in the document (every element counts, metadata included).
MAX_ELEMENTS = 5000
#: Longest value of an attribute other than path data (``d``, ``points``).
MAX_ATTRIBUTE_CHARS = 10_000
#: Longest path data (``d`` of a path, ``points`` of a polyline or polygon).
MAX_PATH_DATA_CHARS = 400_000
#: Most path commands in the whole drawing, implicit repeats counted one each.
MAX_PATH_COMMANDS = 100_000
#: Most points one element may produce (curves flattened, 24 points each).
MAX_ELEMENT_POINTS = 20_000
#: Most points the whole drawing may produce.
MAX_POINTS = 200_000
#: Largest magnitude of a number in geometry or a transform: far beyond any
#: drawing, small enough that sums, squares and products of a few stay finite.
MAX_COORDINATE = 1e9
#: Most operations (``translate``, ``matrix``, …) in one ``transform`` attribute.
MAX_TRANSFORMS = 32
#: Most (point, skeleton segment) pairs projected: every point of every line is
#: measured against every segment of the skeleton (~30 ns a pair).
MAX_PROJECTION_PAIRS = 50_000_000


@dataclass
class Budget:
    """What is left of the drawing-wide limits while one document is read."""

    commands: int = MAX_PATH_COMMANDS
    points: int = MAX_POINTS
    pairs: int = MAX_PROJECTION_PAIRS

    def spend_command(self) -> None:
        self.commands -= 1
        if self.commands < 0:
            raise SvgImportError(
                f"the drawing has more than {MAX_PATH_COMMANDS} path commands; "
                f"the limit is {MAX_PATH_COMMANDS}", limit=MAX_PATH_COMMANDS)

    def spend_points(self, n: int) -> None:
        self.points -= n
        if self.points < 0:
            raise SvgImportError(
                f"the drawing has more than {MAX_POINTS} points; the limit is {MAX_POINTS}",
                limit=MAX_POINTS)

    def spend_pairs(self, points: int, segments: int) -> None:
        self.pairs -= points * segments
        if self.pairs < 0:
            raise SvgImportError(
                f"the drawing projects more than {MAX_PROJECTION_PAIRS} (point, skeleton "
                f"segment) pairs (a skeleton of {segments} segments); the limit is "
                f"{MAX_PROJECTION_PAIRS}: simplify the symmetry path or the lines",
                limit=MAX_PROJECTION_PAIRS)
