"""Helpers of the line-art tests: a form's preview SVG read back as polylines, and the
measures an artist would take of a drawing (mirror symmetry, the angle of a corner)."""

from __future__ import annotations

import re

import numpy as np

_PATH = re.compile(r'<path class="(exterior|interior)"[^>]* d="([^"]*)"')


def preview_lines(svg: str) -> dict[str, list[np.ndarray]]:
    """The stroked lines of a form preview (:func:`engine.elements.render.render_form_svg`),
    ``{"exterior": [...], "interior": [...]}``, each (m, 2) in the document's (SVG) units."""
    out: dict[str, list[np.ndarray]] = {"exterior": [], "interior": []}
    for cls, d in _PATH.findall(svg):
        nums = [float(v) for v in re.findall(r"-?[0-9.]+(?:e-?[0-9]+)?", d)]
        out[cls].append(np.array(nums).reshape(-1, 2))
    return out


def evenly(xy: np.ndarray, n: int) -> np.ndarray:
    """``n`` points spread evenly along the polyline ``xy``, its ends kept."""
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    at = np.linspace(0.0, arc[-1], n)
    return np.column_stack([np.interp(at, arc, xy[:, 0]), np.interp(at, arc, xy[:, 1])])


def distance_to_polyline(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """(m,) distance of every point of ``pts`` to the polyline ``poly`` (n, 2)."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    len2 = np.maximum((ab * ab).sum(-1), 1e-300)
    out = []
    for i in range(0, pts.shape[0], 256):  # (256, n) arrays at a time
        ap = pts[i:i + 256, None, :] - a[None]
        t = np.clip((ap * ab).sum(-1) / len2, 0.0, 1.0)
        out.append(np.linalg.norm(ap - t[..., None] * ab, axis=-1).min(axis=1))
    return np.concatenate(out)


def mirror_error(one: np.ndarray, other: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """How far ``one`` reflected in the line through ``a`` and ``b`` lies from ``other``
    (the largest distance): 0 for a drawing symmetric about that line."""
    u = (b - a) / np.linalg.norm(b - a)
    rel = evenly(one, 1000) - a
    along = rel @ u
    mirrored = a + 2.0 * along[:, None] * u - rel
    return float(distance_to_polyline(mirrored, evenly(other, 1000)).max())


def max_turn_deg(xy: np.ndarray, step: float) -> float:
    """The largest turn (degrees) between consecutive chords of a polyline, its points
    taken ``step`` apart along it (finer, the document's rounding would show)."""
    length = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum())
    v = np.diff(evenly(xy, max(3, int(length / step) + 1)), axis=0)
    ang = np.arctan2(v[:, 1], v[:, 0])
    turn = np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi)
    return float(np.degrees(turn.max())) if turn.size else 0.0


def apex_angle_deg(xy: np.ndarray, reach: float = 0.1) -> float:
    """The angle (degrees) at the apex of a V-shaped polyline: the point farthest from the
    chord of its ends, measured with the points ``reach`` of each arm's length away (a
    rounded apex measures near 180°, a sharp one its angle)."""
    a, b = xy[0], xy[-1]
    u = (b - a) / np.linalg.norm(b - a)
    rel = xy - a
    k = int(np.argmax(np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0])))
    apex = xy[k]
    arms = []
    for side in (xy[:k + 1][::-1], xy[k:]):
        seg = np.linalg.norm(np.diff(side, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(seg)])
        at = reach * arc[-1]
        arms.append(np.array([np.interp(at, arc, side[:, 0]),
                              np.interp(at, arc, side[:, 1])]) - apex)
    c = arms[0] @ arms[1] / (np.linalg.norm(arms[0]) * np.linalg.norm(arms[1]))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def angle_deg(p: np.ndarray, apex: np.ndarray, q: np.ndarray) -> float:
    """The angle p–apex–q in degrees."""
    u, v = p - apex, q - apex
    c = u @ v / (np.linalg.norm(u) * np.linalg.norm(v))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
