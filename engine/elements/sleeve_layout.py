"""Sleeves laid along a knotwork cord (seed §3: sleeves bound cell segment by cell segment).

Every *cell segment* of a cord — the part between consecutive site visits
(``CordCurve.segment_bounds``) — is given the sleeve named for the turn the cord
takes there (:func:`engine.elements.sleeve.segment_turns`) through a mapping
``{"straight": ..., "left": ..., "right": ...}`` of sleeve names, and
:func:`sleeve_lines` fits them and joins the lines that run through from segment
to segment (the edges, a double line's strands) into single polylines: the guide
curve is G2 and every sleeve's through lines sit at the same ``d`` at both ends,
so the joined lines are continuous with continuous tangents.

Fitted segment by segment, each sleeve is stretched over its own segment, so the
marks (chevrons) of a cord are as unequal as its segments: a bounce off a break
is shorter than a step between crossings. With a *period* the sleeves are laid
out the way an artist spaces them instead (:class:`SleevePlan`): the cord is cut
into *portions*, the longest stretches given one sleeve, less what will not be
seen — the gaps where the cord passes under another, known once its visible
runs are (the renderer lays a knotwork's sleeves over them:
:mod:`engine.render.sleeves`) — and cut at *joints* such as pointed tips; each
portion holds a whole number of equal *units*, about a period each, one sleeve
to a unit, its marks all one period long. So the marks of every visible piece
are evenly spaced and all the same size.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

import engine.defaults as D
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

from .builtins import builtin_sleeve_objects
from .lines import ElementError
from .sleeve import (
    _ENDS,
    DEFAULT_SLEEVE_MAPPING,
    FittedLine,
    Sleeve,
    _marks,
    fit_sleeve,
    segment_turns,
)

__all__ = ["SleevePlan", "sleeve_lines", "sleeve_plan"]


@dataclass(frozen=True, eq=False)
class SleevePlan:
    """The sleeves of one cord, to be fitted (:meth:`fit`) once what is hidden is known.

    Attributes:
        curve: the cord's centre line.
        bounds: (n + 1,) arc lengths of its cell segments' ends.
        names: the sleeve of each segment, by name.
        sleeves: name → sleeve, for every name used.
        width: the cord width, cells.
        period: the length of a unit, cells; None to fit each segment once,
            stretched over it (no portions, nothing hidden, no joints).
        joints: arc lengths where portions are cut although their sleeve runs on.
        spacing: the largest step between the fitted lines' points, cells.
    """

    curve: SampledCurve
    bounds: np.ndarray
    names: tuple[str, ...]
    sleeves: Mapping[str, Sleeve]
    width: float
    period: float | None = None
    joints: np.ndarray = field(default_factory=lambda: np.zeros(0))
    spacing: float = 0.01

    def fit(self, hidden: Any = None, *, interior: bool = False) -> list[FittedLine]:
        """Every line of the plan's sleeves, joined where they run on from unit to unit.

        ``hidden``: (k, 2) arc-length intervals that will not be seen (with a
        period only): taken off the portions before their marks are laid out.
        ``interior``: only the interior lines (a renderer draws the edges itself).
        The lines that are not marks (the edges, a double line's strands) are laid
        on the whole portions, so that they reach into what is hidden, for the
        renderer to end them on the gap's own boundary.

        Returns:
            Lines running through (the edges; a closed cord's come back closed)
            first, then the marks of each unit.
        """
        if self.period is None:
            units: list[tuple[float, float, str, float | None]] = [
                (float(a), float(b), name, None) for a, b, name
                     in zip(self.bounds[:-1], self.bounds[1:], self.names, strict=True)]
            return _join(*self._fitted(units, None, interior))
        lines, meets = self._fitted(self._units(None), False, interior)
        # A unit too short to hold its marks at their size (beside a gap, a tip's
        # short leg) holds none: marks all of one size, or none.
        period = self.period
        roomy = [u for u in self._units(hidden)
                 if u[1] - u[0] >= _mark_extent(self.sleeves[u[2]]) * period - 1e-9]
        marks, _ = self._fitted(roomy, True, interior)
        return _join(lines, meets) + [ln for unit in marks for ln in unit]

    def _units(self, hidden: Any) -> list[tuple[float, float, str, float | None]]:
        assert self.period is not None
        cuts = np.zeros((0, 2)) if hidden is None else np.asarray(hidden, dtype=np.float64)
        at = self.joints.reshape(-1, 1)
        cuts = np.concatenate([cuts.reshape(-1, 2), np.hstack([at, at])])  # joints: no length
        units = _units(self.bounds, list(self.names), bool(self.curve.closed), self.period, cuts)
        return [(a, b, name, self.period) for a, b, name in units]

    def _fitted(
        self,
        units: list[tuple[float, float, str, float | None]],
        marks: bool | None,
        interior: bool,
    ) -> tuple[list[list[FittedLine]], list[bool]]:
        """Each unit's lines (only its marks, only the others, or all: ``marks``
        True, False, None; only the interior ones if ``interior``), marks numbered
        along the cord; and whether each unit ends where the next one starts."""
        chosen = {name: _chosen(sleeve, marks, interior) for name, sleeve in self.sleeves.items()}
        pieces: list[list[FittedLine]] = []
        count = 0
        for a, b, name, mark_length in units:
            fitted = fit_sleeve(self.sleeves[name], self.curve, a, b, self.width,
                                spacing=self.spacing, mark_length=mark_length,
                                only=chosen[name]) if chosen[name] else []
            fitted, count = _numbered(fitted, count)
            pieces.append(fitted)
        return pieces, _meets(units, self.curve)


def _chosen(sleeve: Sleeve, marks: bool | None, interior: bool) -> set[int]:
    """The sleeve's lines to fit: only its marks', only the others, or all (``marks``
    True, False, None); only the interior ones if ``interior``."""
    in_mark = _marks(sleeve)
    return {i for i, ln in enumerate(sleeve.lines)
            if (marks is None or (i in in_mark) == marks) and not (interior and ln.exterior)}


def _numbered(fitted: list[FittedLine], count: int) -> tuple[list[FittedLine], int]:
    """A unit's lines with their marks numbered on from ``count``, and the next number."""
    here = [ln.mark for ln in fitted if ln.mark is not None]
    if not here:
        return fitted, count
    return ([replace(ln, mark=ln.mark + count) if ln.mark is not None else ln for ln in fitted],
            count + max(here) + 1)


def _meets(units: list[tuple[float, float, str, float | None]], curve: SampledCurve
           ) -> list[bool]:
    """Whether each unit ends where the next one starts (a closed cord's last unit: where
    the first starts, a lap on)."""
    length = float(curve.length)
    meets = []
    for k, (_, b, _, _) in enumerate(units):
        gap = units[(k + 1) % len(units)][0] - b
        if curve.closed:
            gap = (gap + length / 2) % length - length / 2
        meets.append(bool(curve.closed or k + 1 < len(units))
                     and abs(gap) < 1e-9 * max(1.0, length))
    return meets


def sleeve_plan(
    cord_curve: Any,
    cord: Any = None,
    mapping: Mapping[str, str] | None = None,
    width: float = D.CORD_WIDTH,
    *,
    sleeves: Mapping[str, Sleeve] | None = None,
    spacing: float = 0.01,
    period: float | None = None,
    joints: Any = None,
) -> SleevePlan:
    """The sleeves of a knotwork cord, chosen segment by segment (arguments as
    :func:`sleeve_lines`), not yet fitted."""
    if sleeves is None:
        sleeves = builtin_sleeve_objects()
    mapping = dict(DEFAULT_SLEEVE_MAPPING if mapping is None else mapping)
    resolved: dict[str, Sleeve] = {}
    for turn in ("straight", "left", "right"):
        name = mapping.get(turn)
        if name is None:
            raise ElementError(f"the sleeve mapping has no entry for {turn!r} turns")
        if name not in sleeves:
            raise ElementError(f"sleeve {name!r} (for {turn!r} turns) is not known")
        resolved[name] = sleeves[name]
    if period is not None and not period > 0.0:
        raise GeometryError(f"the sleeve period must be positive, got {period}")
    names = tuple(mapping[turn] for turn in segment_turns(cord_curve, cord))
    return SleevePlan(
        cord_curve.curve,
        np.asarray(cord_curve.segment_bounds, dtype=np.float64),
        names,
        resolved,
        float(width),
        period,
        np.zeros(0) if joints is None else np.asarray(joints, dtype=np.float64).reshape(-1),
        spacing,
    )


def sleeve_lines(
    cord_curve: Any,
    cord: Any = None,
    mapping: Mapping[str, str] | None = None,
    width: float = D.CORD_WIDTH,
    *,
    sleeves: Mapping[str, Sleeve] | None = None,
    spacing: float = 0.01,
    period: float | None = None,
    hidden: Any = None,
    joints: Any = None,
) -> list[FittedLine]:
    """Every line of the sleeves bound along a knotwork cord, joined at the boundaries.

    Without ``period`` every cell segment gets its sleeve once, stretched over it.
    With ``period`` (cells) the cord is cut into portions — the longest runs of
    consecutive segments given the same sleeve, less ``hidden`` ((k, 2)
    arc-length intervals that will not be seen), cut at ``joints`` — each
    divided into ``max(1, round(length / period))`` equal units carrying the
    sleeve once, its marks ``period`` long (none in a unit too short to hold
    them): see the module docstring.

    Args:
        cord_curve: a :class:`engine.curves.assemble.CordCurve` (``curve``,
            ``segment_bounds``).
        cord: the traced :class:`engine.tracer.Cord` (its turns choose the
            sleeves); ``None`` to read the turns from the curvature.
        mapping: turn → sleeve name, default :data:`DEFAULT_SLEEVE_MAPPING`.
        width: the cord width in cells.
        sleeves: name → sleeve; default the built-ins.

    Returns:
        Lines running through every segment (the cord's edges; a closed cord's
        edges come back as closed lines) first, then the strokes of each segment.
    """
    plan = sleeve_plan(cord_curve, cord, mapping, width, sleeves=sleeves, spacing=spacing,
                       period=period, joints=joints)
    return plan.fit(hidden)


def _mark_extent(sleeve: Sleeve) -> float:
    """The longest reach along ``s`` of any mark of the sleeve (1 if it has none)."""
    reach: dict[int, tuple[float, float]] = {}
    for i, (m, _) in _marks(sleeve).items():
        lo, hi = sleeve.lines[i].s_range
        was = reach.get(m, (lo, hi))
        reach[m] = (min(was[0], lo), max(was[1], hi))
    return max((hi - lo for lo, hi in reach.values()), default=1.0) or 1.0


def _units(
    bounds: np.ndarray,
    names: list[str],
    closed: bool,
    period: float,
    hidden: Any = None,
) -> list[tuple[float, float, str]]:
    """``(σ0, σ1, sleeve)`` of every unit, in order along the cord (see
    :func:`sleeve_lines`): the portions between the boundaries where the sleeve
    changes, less what is ``hidden``, each cut into equal units about ``period``
    long. A closed cord's portion may run across its start (σ1 then passes its
    length)."""
    length = float(bounds[-1] - bounds[0])
    gaps = np.zeros((0, 2)) if hidden is None else np.asarray(hidden, dtype=np.float64)
    gaps = gaps.reshape(-1, 2)
    spans = _portions(bounds, names, closed, gaps)
    if closed:  # the gaps as seen from portions anywhere in [−length, 3·length)
        gaps = np.concatenate([gaps + turn * length for turn in (-1, 0, 1, 2)])
    gaps = gaps[np.argsort(gaps[:, 0])]
    out: list[tuple[float, float, str]] = []
    for a, b, name in spans:
        for u, v in _visible(a, b, gaps):
            m = max(1, round((v - u) / period))
            edges = np.linspace(u, v, m + 1)
            out.extend((float(x), float(y), name) for x, y in itertools.pairwise(edges))
    return out


def _portions(bounds: np.ndarray, names: list[str], closed: bool, gaps: np.ndarray
              ) -> list[tuple[float, float, str]]:
    """``(σ0, σ1, sleeve)`` of the longest runs of consecutive segments with one sleeve
    (a closed cord's last may run across its start; with one sleeve all round, from
    the end of the first gap)."""
    n = len(names)
    length = float(bounds[-1] - bounds[0])
    starts = [b for b in range(n) if (b == 0 and not closed) or names[b] != names[b - 1]]
    if not starts:  # a closed cord with one sleeve all round: from the end of a gap
        a = float(gaps[0, 1]) if gaps.size else float(bounds[0])
        return [(a, a + length, names[0])]
    ends = [*starts[1:], starts[0] + n if closed else n]
    # bounds[n] is bounds[0] + length on a closed cord: past it, wrap round.
    return [(float(bounds[a]),
             float(bounds[b]) if b <= n else float(bounds[b - n]) + length, names[a])
            for a, b in zip(starts, ends, strict=True)]


def _visible(a: float, b: float, gaps: np.ndarray) -> list[tuple[float, float]]:
    """``[a, b]`` less the ``gaps`` (sorted by start), as intervals longer than _ENDS."""
    out = []
    for g0, g1 in gaps[(gaps[:, 0] < b) & (gaps[:, 1] > a)].tolist():
        if g0 > a:
            out.append((a, min(g0, b)))
        a = max(a, g1)
    out.append((a, b))
    return [(u, v) for u, v in out if v - u > _ENDS]


def _join(pieces: list[list[FittedLine]], meets: list[bool]) -> list[FittedLine]:
    """Chain the through lines of consecutive units (same flag, same end offset)
    where unit k ends where the next one starts (``meets[k]``; the last unit of a
    closed cord is followed by the first)."""
    through = [[j for j, ln in enumerate(lines) if ln.ends is not None] for lines in pieces]
    singles = [ln for lines in pieces for ln in lines if ln.ends is None]
    nxt = _links(pieces, through, meets)
    out: list[FittedLine] = []
    seen: set[tuple[int, int]] = set()
    for head in _heads(through, set(nxt.values())):
        if head in seen:
            continue
        chain, loop = _chain(head, nxt, seen)
        out.append(_chained([pieces[k][j] for k, j in chain], loop))
    return out + singles


def _heads(through: list[list[int]], taken: set[tuple[int, int]]) -> list[tuple[int, int]]:
    """Where chains start: every through line no other continues, in order, then (for
    the loops) every one that is continued."""
    lines = [(k, j) for k, idx in enumerate(through) for j in idx]
    return [h for h in lines if h not in taken] + [h for h in lines if h in taken]


def _end_offset(ln: FittedLine, at_end: bool) -> tuple[bool, float]:
    """A through line's flag and its offset at its segment's end (or start)."""
    assert ln.ends is not None
    return ln.exterior, ln.ends[1 if at_end else 0]


def _links(pieces: list[list[FittedLine]], through: list[list[int]], meets: list[bool]
           ) -> dict[tuple[int, int], tuple[int, int]]:
    """Each through line ``(unit, line)`` → the one it continues as in the next unit:
    the first there, not yet taken, with its flag and starting at its end offset."""
    n = len(pieces)
    nxt: dict[tuple[int, int], tuple[int, int]] = {}
    taken: set[tuple[int, int]] = set()
    for k in range(n):
        k2 = (k + 1) % n
        if not meets[k]:
            continue
        for j in through[k]:
            want = _end_offset(pieces[k][j], True)
            for j2 in through[k2]:
                got = _end_offset(pieces[k2][j2], False)
                if ((k2, j2) not in taken and got[0] == want[0]
                        and abs(got[1] - want[1]) < 1e-6):
                    nxt[(k, j)] = (k2, j2)
                    taken.add((k2, j2))
                    break
    return nxt


def _chain(head: tuple[int, int], nxt: dict[tuple[int, int], tuple[int, int]],
           seen: set[tuple[int, int]]) -> tuple[list[tuple[int, int]], bool]:
    """The lines linked from ``head`` on, up to one already ``seen`` (marked seen as
    they are taken), and whether they come round to ``head``: a loop."""
    chain = [head]
    seen.add(head)
    node = head
    while node in nxt:
        node = nxt[node]
        if node == head:
            return chain, True
        if node in seen:
            break
        chain.append(node)
        seen.add(node)
    return chain, False


def _chained(parts: list[FittedLine], loop: bool) -> FittedLine:
    """One line through ``parts`` (each starting where the last ends: the shared point
    kept once); a loop drops the last point, the first again."""
    xy = [parts[0].xy] + [p.xy[1:] for p in parts[1:]]
    sg = [parts[0].sigma] + [p.sigma[1:] for p in parts[1:]]
    xy_all, sg_all = np.vstack(xy), np.concatenate(sg)
    if loop:
        xy_all, sg_all = xy_all[:-1], sg_all[:-1]
    return FittedLine(xy_all, sg_all, parts[0].exterior, loop, parts[0].name)
