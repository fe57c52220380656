"""SVG geometry: path data and ``transform`` attributes as numpy point arrays.

:func:`parse_path` reads path data (M L H V C S Q T A Z, absolute and
relative, implicit repeats) into polylines, sampling curves and arcs;
:func:`parse_transform` reads a ``transform`` attribute into a 3 × 3 matrix.
Both refuse malformed input with :class:`SvgImportError`, and input beyond
the bounds of :mod:`engine.elements.svg_limits` (numbers beyond
``MAX_COORDINATE``, more than ``MAX_PATH_COMMANDS`` commands or
``MAX_ELEMENT_POINTS`` points, more than ``MAX_TRANSFORMS`` operations, a
singular transform) before doing the work. The importer
(:mod:`engine.elements.svg_import`) decides which elements may be read at all.
"""

from __future__ import annotations

import math
import re

import numpy as np

from .svg_limits import (
    MAX_COORDINATE,
    MAX_ELEMENT_POINTS,
    MAX_POINTS,
    MAX_TRANSFORMS,
    Budget,
    SvgImportError,
)

__all__ = ["MAX_POINTS", "SvgImportError", "bounded", "parse_path", "parse_transform"]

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


def _bezier(p: list[np.ndarray], n: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n + 1)[1:, None]
    if len(p) == 3:
        return (1 - t) ** 2 * p[0] + 2 * (1 - t) * t * p[1] + t**2 * p[2]
    return ((1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1] + 3 * (1 - t) * t**2 * p[2]
            + t**3 * p[3])


def _arc(p0: np.ndarray, rx: float, ry: float, phi_deg: float, large: bool, sweep: bool,
         p1: np.ndarray, n: int) -> np.ndarray:
    """Points of an SVG elliptical arc (endpoint parametrisation, SVG 1.1 F.6.5)."""
    rx, ry = abs(rx), abs(ry)
    if rx < _TINY_RADIUS or ry < _TINY_RADIUS or np.allclose(p0, p1):
        return p1[None, :]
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
    return np.column_stack([c * ex - s * ey + cx, s * ex + c * ey + cy])


def parse_path(d: str, steps: int = 24, budget: Budget | None = None
               ) -> list[tuple[np.ndarray, bool]]:
    """The subpaths of SVG path data as ``(points (m, 2), closed)``, curves flattened.

    Supports M L H V C S Q T A Z, absolute and relative, with implicit repeats.
    ``budget`` carries the drawing-wide limits across calls (commands, points);
    without one, a fresh budget bounds this path alone.

    Raises:
        SvgImportError: on malformed path data, or path data beyond a limit.
    """
    budget = budget if budget is not None else Budget()
    tokens = _TOKEN.findall(d)
    if re.sub(r"[\s,]", "", d) != "".join(tokens):
        raise SvgImportError("path data contains characters that are not commands or numbers")
    out: list[tuple[np.ndarray, bool]] = []
    pts: list[np.ndarray] = []
    cur = np.zeros(2)
    start = np.zeros(2)
    last_ctrl: np.ndarray | None = None
    last_cmd = ""
    i = 0
    cmd = ""
    flushed = 0  # points in ``out``: a running count, not a sum over ``out`` every step

    def flush(closed: bool) -> None:
        nonlocal pts, flushed
        # A closed subpath needs three points to enclose anything; "M0 0 L1 1 Z" draws
        # one segment there and back, which is the open line it looks like.
        if len(pts) >= 2:
            out.append((np.array(pts), closed and len(pts) >= 3))
            flushed += len(pts)
        pts = []

    while i < len(tokens):
        budget.spend_command()  # before the work: a million "z" are a million steps
        tok = tokens[i]
        if tok.isalpha():
            cmd = tok
            i += 1
            if cmd in "Zz":
                if pts:
                    flush(True)
                cur = start.copy()
                last_cmd, last_ctrl = "Z", None
                continue
        elif not cmd:
            raise SvgImportError("path data must start with a moveto (M or m)")
        elif cmd in "Zz":  # a number after a closepath: it would never be consumed
            raise SvgImportError(f"path data has the number {tok} after a closepath ({cmd})")
        up = cmd.upper()
        n = _ARGS[up]
        if i + n > len(tokens) or any(t.isalpha() for t in tokens[i:i + n]):
            raise SvgImportError(f"path command {cmd!r} needs {n} numbers")
        try:
            a = [float(t) for t in tokens[i:i + n]]
        except ValueError as exc:
            raise SvgImportError(f"bad number in path data: {exc}") from None
        bounded(a, "path data")
        i += n
        rel = cmd.islower()
        base = cur if rel else np.zeros(2)
        if up == "M":
            flush(False)
            cur = base + a[:2]
            start = cur.copy()
            pts = [cur.copy()]
            cmd = "l" if rel else "L"  # implicit lineto after a moveto
            last_ctrl = None
        elif up in "LHV":
            if up == "L":
                cur = base + a[:2]
            elif up == "H":
                cur = np.array([(cur[0] if rel else 0.0) + a[0], cur[1]])
            else:
                cur = np.array([cur[0], (cur[1] if rel else 0.0) + a[0]])
            pts.append(cur.copy())
            last_ctrl = None
        elif up in "CS":
            if up == "C":
                c1, c2, p = base + a[0:2], base + a[2:4], base + a[4:6]
            else:
                c1 = 2 * cur - last_ctrl if last_ctrl is not None and last_cmd in "CS" else cur
                c2, p = base + a[0:2], base + a[2:4]
            pts.extend(_bezier([cur, c1, c2, p], steps))
            last_ctrl, cur = c2, p
        elif up in "QT":
            if up == "Q":
                c1, p = base + a[0:2], base + a[2:4]
            else:
                c1 = 2 * cur - last_ctrl if last_ctrl is not None and last_cmd in "QT" else cur
                p = base + a[0:2]
            pts.extend(_bezier([cur, c1, p], steps))
            last_ctrl, cur = c1, p
        elif up == "A":
            p = base + a[5:7]
            pts.extend(_arc(cur, a[0], a[1], a[2], a[3] != 0, a[4] != 0, p, steps))
            cur, last_ctrl = p, None
        last_cmd = up
        if flushed + len(pts) > MAX_ELEMENT_POINTS:
            raise SvgImportError(
                f"path data makes more than {MAX_ELEMENT_POINTS} points; the limit is "
                f"{MAX_ELEMENT_POINTS} points per element", limit=MAX_ELEMENT_POINTS)
    flush(False)
    budget.spend_points(flushed)
    return out


# ---------------------------------------------------------------- transforms

_TRANSFORM = re.compile(r"(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)")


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
        try:
            v = [float(x) for x in re.split(r"[\s,]+", args.strip()) if x]
        except ValueError:
            raise SvgImportError(f"transform {name}({args[:80]}) has a bad number") from None
        bounded(v, f"transform {name}(…)")
        t = np.eye(3)
        if name == "matrix" and len(v) == 6:
            t[0], t[1] = [v[0], v[2], v[4]], [v[1], v[3], v[5]]
        elif name == "translate" and len(v) in (1, 2):
            t[0, 2], t[1, 2] = v[0], (v[1] if len(v) == 2 else 0.0)
        elif name == "scale" and len(v) in (1, 2):
            t[0, 0], t[1, 1] = v[0], (v[1] if len(v) == 2 else v[0])
        elif name == "rotate" and len(v) in (1, 3):
            a = math.radians(v[0])
            r = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0],
                          [0, 0, 1]])
            if len(v) == 3:
                tr, back = np.eye(3), np.eye(3)
                tr[:2, 2], back[:2, 2] = v[1:], [-v[1], -v[2]]
                r = tr @ r @ back
            t = r
        elif name in ("skewX", "skewY") and len(v) == 1:
            t[0 if name == "skewX" else 1, 1 if name == "skewX" else 0] = math.tan(
                math.radians(v[0]))
        else:
            raise SvgImportError(f"transform {name}({args[:80]}) has the wrong number of values")
        if t[0, 0] * t[1, 1] - t[0, 1] * t[1, 0] == 0:
            raise SvgImportError(f"transform {name}({args[:80]}) is singular (determinant 0)")
        m = m @ t
    return m
