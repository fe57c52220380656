"""SVG geometry: path data and ``transform`` attributes as numpy point arrays.

:func:`parse_path` reads path data (M L H V C S Q T A Z, absolute and
relative, implicit repeats) into polylines, sampling curves and arcs, and finds
their *corners*: the joints between commands where the drawn tangent turns by
more than :data:`CORNER_ANGLE` (measured on the exact tangents of each command,
so the samples of a flattened curve are never corners and smooth joins — ``S``,
``T`` — are not either); :func:`polyline_corners` does the same for the vertices
of a polyline. :func:`parse_transform` reads a ``transform`` attribute into a
3 × 3 matrix; an affine map keeps a corner a corner and a smooth join smooth.
Both refuse malformed input with :class:`SvgImportError`, and input beyond
the bounds of :mod:`engine.elements.svg_limits` (numbers beyond
``MAX_COORDINATE``, more than ``MAX_PATH_COMMANDS`` commands or
``MAX_ELEMENT_POINTS`` points, more than ``MAX_TRANSFORMS`` operations, a
singular transform) before doing the work. The importer
(:mod:`engine.elements.svg_import`) decides which elements may be read at all.

Why our own reader and not svgelements' (vpype's, weighed for this; 1.9.6):
its ``Path`` scans back to the subpath's moveto at every closepath (8000 ``z``
take 10 s; our limits allow 100,000), finds an arc's sweep by ``acos`` (a
radius-1e9 arc from (1, 1) to (9, 1) with sweep 0 becomes a circle 2e9 across),
reflects a Q's control into an S and a C's into a T (SVG 1.1 §8.3.6–7 start
them at the current point), refuses the number ``3.``, divides by zero on
radii below ~1e-162, and ends silently at characters it does not know. Wrapping
it would leave our lexer, limits, arcs and reflections — everything but the
Bézier formula. ``tests/engine/test_svg_path.py`` holds this reader to
svgelements on well-formed path data, and to SVG where svgelements departs.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator
from typing import NamedTuple

import numpy as np

from .svg_limits import (
    MAX_COORDINATE,
    MAX_ELEMENT_POINTS,
    MAX_POINTS,
    MAX_TRANSFORMS,
    Budget,
    SvgImportError,
)

__all__ = [
    "CORNER_ANGLE",
    "MAX_POINTS",
    "Subpath",
    "SvgImportError",
    "bounded",
    "parse_path",
    "parse_transform",
    "polyline_corners",
    "turn_angles",
]

#: A joint whose drawn tangent turns by more than this (degrees) is a corner: the
#: apex of a V. Below it the join reads as smooth (a polyline drawn densely along a
#: curve turns by a few degrees at each vertex).
CORNER_ANGLE = 10.0

#: Radii below this are a straight line (as radius 0 is in SVG): their squares
#: would underflow to zero in the endpoint-to-centre conversion.
_TINY_RADIUS = 1e-9


def bounded(values: list[float], what: str) -> list[float]:
    """``values``, refused if one is not finite or beyond ``MAX_COORDINATE``."""
    for v in values:
        if not abs(v) <= MAX_COORDINATE:  # also false for nan
            raise SvgImportError(
                f"{what} has the number {v:g}, beyond ±{MAX_COORDINATE:g}; "
                f"the limit is {MAX_COORDINATE:g}", limit=MAX_COORDINATE)
    return values


_TOKEN = re.compile(r"[MmLlHhVvCcSsQqTtAaZz]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


class Subpath(NamedTuple):
    """One subpath: ``points`` (m, 2), ``closed``, and ``turns`` (m,): the angle in
    degrees the drawn tangent turns by at each point (0 inside a flattened curve)."""

    points: np.ndarray
    closed: bool
    turns: np.ndarray

    @property
    def corners(self) -> np.ndarray:
        """Indices of the points that are corners (turn above :data:`CORNER_ANGLE`)."""
        return np.flatnonzero(self.turns > CORNER_ANGLE)


def turn_angles(t_in: np.ndarray, t_out: np.ndarray) -> np.ndarray:
    """(k,) angles in degrees between tangent directions ``t_in`` and ``t_out`` (k, 2)."""
    cross = t_in[:, 0] * t_out[:, 1] - t_in[:, 1] * t_out[:, 0]
    dot = (t_in * t_out).sum(axis=1)
    return np.degrees(np.abs(np.arctan2(cross, dot)))


def polyline_corners(points: np.ndarray, closed: bool) -> np.ndarray:
    """(m,) turn (degrees) at every vertex of a polyline; 0 at the ends of an open one.
    Repeated points are stepped over (the turn is counted at the last of them)."""
    turns = np.zeros(points.shape[0])
    step = np.diff(np.vstack([points, points[:1]]) if closed else points, axis=0)
    seg = np.flatnonzero(np.hypot(step[:, 0], step[:, 1]) > 0.0)  # segment i: point i → i+1
    if seg.size < 2:
        return turns
    prev, nxt = (seg, np.roll(seg, -1)) if closed else (seg[:-1], seg[1:])
    turns[nxt] = turn_angles(step[prev], step[nxt])  # at the start of the next segment
    return turns


def _direction(*vectors: np.ndarray) -> np.ndarray | None:
    """The first of ``vectors`` that is not zero (a tangent), or None."""
    for v in vectors:
        if np.hypot(v[0], v[1]) > 0.0:
            return v
    return None


def _bezier(p: list[np.ndarray], n: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n + 1)[1:, None]
    if len(p) == 3:
        return (1 - t) ** 2 * p[0] + 2 * (1 - t) * t * p[1] + t**2 * p[2]
    return ((1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1] + 3 * (1 - t) * t**2 * p[2]
            + t**3 * p[3])


def _arc(p0: np.ndarray, rx: float, ry: float, phi_deg: float, large: bool, sweep: bool,
         p1: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points of an SVG elliptical arc (endpoint parametrisation, SVG 1.1 F.6.5) and its
    tangent directions at the start and the end."""
    rx, ry = abs(rx), abs(ry)
    if rx < _TINY_RADIUS or ry < _TINY_RADIUS or np.allclose(p0, p1):
        return p1[None, :], p1 - p0, p1 - p0
    phi = math.radians(phi_deg)
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = (p0 - p1) / 2.0
    x1, y1 = c * dx + s * dy, -s * dx + c * dy
    lam = x1**2 / rx**2 + y1**2 / ry**2
    if lam > 1:
        rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
    num = rx**2 * ry**2 - rx**2 * y1**2 - ry**2 * x1**2
    den = rx**2 * y1**2 + ry**2 * x1**2
    coef = math.sqrt(max(0.0, num / den)) if den > 0 else 0.0
    if large == sweep:
        coef = -coef
    cx1, cy1 = coef * rx * y1 / ry, -coef * ry * x1 / rx
    cx = c * cx1 - s * cy1 + (p0[0] + p1[0]) / 2
    cy = s * cx1 + c * cy1 + (p0[1] + p1[1]) / 2

    def ang(u: tuple[float, float], v: tuple[float, float]) -> float:
        return math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1])

    th1 = ang((1, 0), ((x1 - cx1) / rx, (y1 - cy1) / ry))
    dth = ang(((x1 - cx1) / rx, (y1 - cy1) / ry), ((-x1 - cx1) / rx, (-y1 - cy1) / ry))
    if not sweep and dth > 0:
        dth -= 2 * math.pi
    elif sweep and dth < 0:
        dth += 2 * math.pi
    t = th1 + dth * np.linspace(0.0, 1.0, n + 1)[1:]
    ex, ey = rx * np.cos(t), ry * np.sin(t)

    def tangent(a: float) -> np.ndarray:  # d/dt of the point at angle a, along the sweep
        dx, dy = -rx * math.sin(a), ry * math.cos(a)
        return math.copysign(1.0, dth) * np.array([c * dx - s * dy, s * dx + c * dy])

    return (np.column_stack([c * ex - s * ey + cx, s * ex + c * ey + cy]),
            tangent(th1), tangent(th1 + dth))


def parse_path(d: str, steps: int = 24, budget: Budget | None = None) -> list[Subpath]:
    """The subpaths of SVG path data (:class:`Subpath`: points (m, 2), closed, the turn
    at every point), curves flattened.

    A turn is measured where one command meets the next (and, on a closed subpath,
    where the closing segment meets its neighbours), between the exact tangents of
    the two commands; a closed subpath whose last point repeats its first counts the
    closing turn at the first.

    Supports M L H V C S Q T A Z, absolute and relative, with implicit repeats;
    the data starts with a moveto, and a command after a closepath starts its
    subpath where the closed one began (SVG 1.1 §8.3.3). ``budget`` carries the
    drawing-wide limits across calls (commands, points); without one, a fresh
    budget bounds this path alone.

    Raises:
        SvgImportError: on malformed path data, or path data beyond a limit.
    """
    budget = budget if budget is not None else Budget()
    drawing = _Drawing(steps)
    for cmd, numbers in _commands(d, budget):
        _draw(drawing, cmd, numbers)
        if drawing.points > MAX_ELEMENT_POINTS:
            raise SvgImportError(
                f"path data makes more than {MAX_ELEMENT_POINTS} points; the limit is "
                f"{MAX_ELEMENT_POINTS} points per element", limit=MAX_ELEMENT_POINTS)
    drawing.end_subpath(closed=False)
    budget.spend_points(drawing.points)
    return drawing.subpaths


def _commands(d: str, budget: Budget) -> Iterator[tuple[str, list[float]]]:
    """Each command of path data with its numbers, as written (``"l"``: relative), an
    implicit repeat as a command of its own (a moveto's repeats are linetos).

    Every command is counted against ``budget`` and its numbers bounded before it is
    yielded, so nothing is drawn beyond a limit (a million ``z`` are a million steps).
    """
    tokens = _TOKEN.findall(d)
    if re.sub(r"[\s,]", "", d) != "".join(tokens):
        raise SvgImportError("path data contains characters that are not commands or numbers")
    if tokens and tokens[0] not in ("M", "m"):
        raise SvgImportError("path data must start with a moveto (M or m)")
    i, cmd = 0, ""
    while i < len(tokens):
        budget.spend_command()
        if tokens[i].isalpha():
            cmd = tokens[i]
            i += 1
            if cmd in "Zz":
                yield cmd, []
                continue
        elif cmd in "Zz":  # a number after a closepath: it would never be consumed
            raise SvgImportError(f"path data has the number {tokens[i]} after a closepath ({cmd})")
        n = _ARGS[cmd.upper()]
        numbers = tokens[i:i + n]
        if len(numbers) < n or any(t.isalpha() for t in numbers):
            raise SvgImportError(f"path command {cmd!r} needs {n} numbers")
        yield cmd, bounded([float(t) for t in numbers], "path data")
        i += n
        if cmd in "Mm":  # implicit linetos after a moveto
            cmd = "l" if cmd == "m" else "L"


class _Drawing:
    """Path data being drawn: the subpaths so far, and the one being drawn — its points,
    where its commands meet with their tangents, its start — with the current point
    and the last control point a smooth curve (S, T) may reflect."""

    def __init__(self, steps: int):
        self.steps = steps
        self.subpaths: list[Subpath] = []
        self.pts: list[np.ndarray] = []
        # (index of the command's first point's predecessor, tangent at start, at end)
        self.joints: list[tuple[int, np.ndarray, np.ndarray]] = []
        self.cur = np.zeros(2)
        self.start = np.zeros(2)
        #: (the commands that may reflect it, the control point) after a curve, else None
        self.control: tuple[str, np.ndarray] | None = None
        self.finished = 0  # points in ``subpaths``: a running count, not a sum every step

    @property
    def points(self) -> int:
        """Points made so far, in every subpath."""
        return self.finished + len(self.pts)

    def end_subpath(self, closed: bool) -> None:
        # A closed subpath needs three points to enclose anything; "M0 0 L1 1 Z" draws
        # one segment there and back, which is the open line it looks like.
        if len(self.pts) >= 2:
            closed = closed and len(self.pts) >= 3
            xy = np.array(self.pts)
            self.subpaths.append(Subpath(xy, closed, _joint_turns(xy, closed, self.joints)))
            self.finished += len(self.pts)
        self.pts, self.joints = [], []

    def move(self, p: np.ndarray) -> None:
        self.end_subpath(closed=False)
        self.cur, self.start = p, p.copy()
        self.pts = [p.copy()]
        self.control = None

    def close(self) -> None:
        if self.pts:
            self.end_subpath(closed=True)
        self.cur = self.start.copy()
        self.control = None

    def reflected(self, family: str) -> np.ndarray:
        """A smooth curve's first control point: the last one reflected in the current
        point after a curve of its ``family`` ("CS", "QT"), else the current point."""
        if self.control is not None and self.control[0] == family:
            return 2 * self.cur - self.control[1]
        return self.cur

    def add(self, p: np.ndarray, points: np.ndarray | list[np.ndarray],
            t0: np.ndarray | None, t1: np.ndarray | None,
            control: tuple[str, np.ndarray] | None = None) -> None:
        """A command from the current point to ``p``: its ``points`` (ending at ``p``),
        its tangents at both ends (None: it has no length), the control point it leaves."""
        if not self.pts:  # after a closepath the next subpath starts where that one did
            self.pts = [self.cur.copy()]
        if t0 is not None and t1 is not None:
            self.joints.append((len(self.pts) - 1, t0, t1))
        self.pts.extend(points)
        self.cur, self.control = p, control


def _line_end(up: str, base: np.ndarray, cur: np.ndarray, a: list[float]) -> np.ndarray:
    """Where a lineto (L), horizontal (H) or vertical lineto (V) ends."""
    if up == "H":
        return np.array([base[0] + a[0], cur[1]])
    if up == "V":
        return np.array([cur[0], base[1] + a[0]])
    return base + a[:2]


def _draw(drawing: _Drawing, cmd: str, a: list[float]) -> None:
    """Draw one command (``a``: its numbers) onto ``drawing``."""
    up = cmd.upper()
    if up == "Z":  # first: a page of them is only the command budget's business
        drawing.close()
        return
    base = drawing.cur if cmd.islower() else np.zeros(2)
    cur, steps = drawing.cur, drawing.steps
    if up == "M":
        drawing.move(base + a[:2])
    elif up in "LHV":
        p = _line_end(up, base, cur, a)
        seg = _direction(p - (drawing.pts[-1] if drawing.pts else cur))  # the drawn segment
        drawing.add(p, [p.copy()], seg, seg)
    elif up in "CS":
        c1, c2, p = ((base + a[0:2], base + a[2:4], base + a[4:6]) if up == "C"
                     else (drawing.reflected("CS"), base + a[0:2], base + a[2:4]))
        drawing.add(p, _bezier([cur, c1, c2, p], steps), _direction(c1 - cur, c2 - cur, p - cur),
                    _direction(p - c2, p - c1, p - cur), ("CS", c2))
    elif up in "QT":
        c1, p = ((base + a[0:2], base + a[2:4]) if up == "Q"
                 else (drawing.reflected("QT"), base + a[0:2]))
        drawing.add(p, _bezier([cur, c1, p], steps), _direction(c1 - cur, p - cur),
                    _direction(p - c1, p - cur), ("QT", c1))
    else:  # A
        p = base + a[5:7]
        arc, t0, t1 = _arc(cur, a[0], a[1], a[2], a[3] != 0, a[4] != 0, p, steps)
        drawing.add(p, arc, _direction(t0), _direction(t1))


def _joint_turns(xy: np.ndarray, closed: bool,
                 drawn: list[tuple[int, np.ndarray, np.ndarray]]) -> np.ndarray:
    """(m,) turn in degrees at every joint of a subpath's commands (0 elsewhere)."""
    turns = np.zeros(xy.shape[0])
    if closed:
        gap = xy[0] - xy[-1]
        if np.hypot(gap[0], gap[1]) > 0.0:  # the closing segment is drawn too
            drawn = [*drawn, (xy.shape[0] - 1, gap, gap)]
        if len(drawn) >= 2:  # the last command meets the first at the start
            drawn = [*drawn, (0, drawn[0][1], drawn[0][2])]
    if len(drawn) < 2:
        return turns
    at = np.array([j for j, _, _ in drawn[1:]])
    t_in = np.array([t1 for _, _, t1 in drawn[:-1]])
    t_out = np.array([t0 for _, t0, _ in drawn[1:]])
    turns[at] = turn_angles(t_in, t_out)
    return turns


# ---------------------------------------------------------------- transforms

_TRANSFORM = re.compile(r"(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)")


def _translate(v: list[float]) -> np.ndarray:
    t = np.eye(3)
    t[0, 2], t[1, 2] = v[0], (v[1] if len(v) == 2 else 0.0)
    return t


def _scale(v: list[float]) -> np.ndarray:
    t = np.eye(3)
    t[0, 0], t[1, 1] = v[0], (v[1] if len(v) == 2 else v[0])
    return t


def _rotate(v: list[float]) -> np.ndarray:
    a = math.radians(v[0])
    r = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    if len(v) == 3:  # about (cx, cy): there and back
        return _translate(v[1:]) @ r @ _translate([-v[1], -v[2]])
    return r


def _skew(axis: int) -> Callable[[list[float]], np.ndarray]:
    def skew(v: list[float]) -> np.ndarray:
        t = np.eye(3)
        t[axis, 1 - axis] = math.tan(math.radians(v[0]))
        return t
    return skew


def _matrix(v: list[float]) -> np.ndarray:
    t = np.eye(3)
    t[0], t[1] = [v[0], v[2], v[4]], [v[1], v[3], v[5]]
    return t


#: Each transform operation: the numbers of values it takes, and its matrix.
_OPERATIONS: dict[str, tuple[tuple[int, ...], Callable[[list[float]], np.ndarray]]] = {
    "matrix": ((6,), _matrix),
    "translate": ((1, 2), _translate),
    "scale": ((1, 2), _scale),
    "rotate": ((1, 3), _rotate),
    "skewX": ((1,), _skew(0)),
    "skewY": ((1,), _skew(1)),
}


def parse_transform(text: str | None) -> np.ndarray:
    """The 3 × 3 matrix of a ``transform`` attribute (identity when there is none).

    Raises:
        SvgImportError: malformed, more than ``MAX_TRANSFORMS`` operations, a number
            beyond ``MAX_COORDINATE``, or an operation that flattens the plane
            (determinant 0: every point after it would fall on a line or a point).
    """
    m = np.eye(3)
    if not text:
        return m
    rest = _TRANSFORM.sub("", text)
    if rest.strip(" ,\t\n"):
        raise SvgImportError(f"transform {text[:80]!r} is not understood")
    ops = _TRANSFORM.findall(text)
    if len(ops) > MAX_TRANSFORMS:
        raise SvgImportError(
            f"a transform has {len(ops)} operations; the limit is {MAX_TRANSFORMS}",
            limit=MAX_TRANSFORMS)
    for name, args in ops:
        m = m @ _operation(name, args)
    return m


def _operation(name: str, args: str) -> np.ndarray:
    """The matrix of one transform operation, ``name(args)``, refused as
    :func:`parse_transform` says."""
    try:
        v = [float(x) for x in re.split(r"[\s,]+", args.strip()) if x]
    except ValueError:
        raise SvgImportError(f"transform {name}({args[:80]}) has a bad number") from None
    bounded(v, f"transform {name}(…)")
    arities, matrix = _OPERATIONS[name]
    if len(v) not in arities:
        raise SvgImportError(f"transform {name}({args[:80]}) has the wrong number of values")
    t = matrix(v)
    if t[0, 0] * t[1, 1] - t[0, 1] * t[1, 0] == 0:
        raise SvgImportError(f"transform {name}({args[:80]}) is singular (determinant 0)")
    return t
