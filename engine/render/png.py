"""PNG: the picture's pixel size, and SVG documents rasterised through cairosvg.

Designs are painted straight from their scene (:mod:`engine.render.raster`);
documents that exist only as SVG text (line art, guide curves, compositions)
go through cairosvg here. Both give the picture the same pixel size: ``size`` is
its longer side (:func:`pixel_size`).
"""

from __future__ import annotations

import re

from engine.errors import CelticError
from engine.limits import MAX_PNG_SIDE

__all__ = ["MAX_PNG_SIDE", "MAX_PNG_WIDTH", "check_size", "pixel_size", "render_png"]

#: The former name of :data:`MAX_PNG_SIDE`, from when ``size`` was the width.
MAX_PNG_WIDTH = MAX_PNG_SIDE

_ROOT = re.compile(r"<svg\b[^>]*>")
_SIZE = {name: re.compile(rf'\s{name}="([0-9]+(?:\.[0-9]+)?)(?:px)?"')
         for name in ("width", "height")}


def check_size(size: object) -> int:
    """``size`` if it is an int in ``1..MAX_PNG_SIDE``, else :class:`CelticError`."""
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= MAX_PNG_SIDE:
        raise CelticError(f"PNG size must be an int in 1..{MAX_PNG_SIDE}, got {size!r}",
                          limit=MAX_PNG_SIDE)
    return size


def pixel_size(width: float, height: float, size: int) -> tuple[int, int]:
    """The ``(width, height)`` in pixels of a picture ``width × height`` (any unit)
    whose longer side is ``size`` pixels: the shorter side keeps the aspect ratio,
    rounded, and is at least one pixel."""
    check_size(size)
    if not (width > 0 and height > 0):
        raise CelticError(f"a picture needs a positive width and height, got {width} × {height}")
    if width >= height:
        return size, max(1, round(size * height / width))
    return max(1, round(size * width / height)), size


def _document_size(svg: str) -> tuple[float, float] | None:
    """``width`` and ``height`` of the document's root ``<svg>``, when plain numbers."""
    root = _ROOT.search(svg)
    if root is None:
        return None
    sizes = [_SIZE[name].search(root.group(0)) for name in ("width", "height")]
    if None in sizes:
        return None
    width, height = (float(m.group(1)) for m in sizes)  # type: ignore[union-attr]
    return (width, height) if width > 0 and height > 0 else None


def render_png(svg: str, size: int, *, background: str | None = None) -> bytes:
    """Rasterise an SVG document to PNG bytes.

    Args:
        svg: an SVG document with a plain ``width`` and ``height``, e.g. from
            :func:`engine.render.render_svg`.
        size: pixels of the image's longer side, ``1 <= size <= MAX_PNG_SIDE``;
            the other side follows the document's aspect ratio (at least one pixel).
        background: a colour under the whole image (for documents that draw no
            background of their own, such as line art); None: transparent.

    Returns:
        The PNG file's bytes; the same document and size give the same bytes.

    Raises:
        CelticError: (a ``ValueError``) if ``size`` is not an int in range, or the
            document has no plain width and height.
    """
    check_size(size)
    dims = _document_size(svg)
    if dims is None:
        raise CelticError("the SVG document needs a plain width and height to be rasterised")
    width, height = pixel_size(*dims, size)
    import cairosvg  # here, not at import: commands that draw no PNG never load it

    return cairosvg.svg2png(bytestring=svg.encode("utf-8"), output_width=width,
                            output_height=height, background_color=background)
