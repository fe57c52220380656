"""PNG from the canonical SVG, through cairosvg (DESIGN.md §3 step 5)."""

from __future__ import annotations

import re

import cairosvg

from engine.errors import CelticError

__all__ = ["MAX_PNG_HEIGHT", "MAX_PNG_WIDTH", "render_png"]

#: Largest pixel width :func:`render_png` accepts (memory and time bound for the service).
MAX_PNG_WIDTH = 4096
#: Largest pixel height: cairo's largest image surface. The height follows the
#: document's aspect ratio, so a thin, tall picture (a 1 × 200 grid) reaches it
#: at a width well inside MAX_PNG_WIDTH.
MAX_PNG_HEIGHT = 32767

_ROOT = re.compile(r"<svg\b[^>]*>")
_SIZE = {name: re.compile(rf'\s{name}="([0-9]+(?:\.[0-9]+)?)(?:px)?"')
         for name in ("width", "height")}


def _aspect(svg: str) -> float | None:
    """Height over width of the document's root ``<svg>``, when both are plain numbers."""
    root = _ROOT.search(svg)
    if root is None:
        return None
    sizes = [_SIZE[name].search(root.group(0)) for name in ("width", "height")]
    if None in sizes:
        return None
    width, height = (float(m.group(1)) for m in sizes)  # type: ignore[union-attr]
    return height / width if width > 0 and height > 0 else None


def render_png(svg: str, size: int, *, background: str | None = None) -> bytes:
    """Rasterise an SVG document to PNG bytes.

    Args:
        svg: an SVG document, e.g. from :func:`engine.render.render_svg`.
        size: pixel width of the image, ``1 <= size <= MAX_PNG_WIDTH``; the height
            follows the document's aspect ratio (at least one pixel).
        background: a colour under the whole image (for documents that draw no
            background of their own, such as line art); None: transparent.

    Returns:
        The PNG file's bytes; the same document and size give the same bytes.

    Raises:
        CelticError: (a ``ValueError``) if ``size`` is not an int in range, or the
            height at that width would be over ``MAX_PNG_HEIGHT``.
    """
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= MAX_PNG_WIDTH:
        raise CelticError(f"PNG width must be an int in 1..{MAX_PNG_WIDTH}, got {size!r}")
    # cairo rounds the height down and cannot make an image outside 1..MAX_PNG_HEIGHT:
    # a wide, flat picture gets one row of pixels (the drawing keeps its aspect inside
    # it); a picture that would be taller than cairo allows is refused, naming the
    # width that fits. Both used to end in cairo's own error (a 500).
    aspect = _aspect(svg)
    height = None
    if aspect is not None and size * aspect < 1:
        height = 1
    elif aspect is not None and size * aspect >= MAX_PNG_HEIGHT + 1:
        fits = max(1, int(MAX_PNG_HEIGHT / aspect))
        raise CelticError(
            f"a PNG {size} px wide of this picture would be {size * aspect:.0f} px tall: "
            f"at most {MAX_PNG_HEIGHT}; at most {fits} px wide fits"
        )
    return cairosvg.svg2png(bytestring=svg.encode("utf-8"), output_width=size,
                            output_height=height, background_color=background)
