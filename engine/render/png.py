"""PNG from the canonical SVG, through cairosvg (DESIGN.md §3 step 5)."""

from __future__ import annotations

import cairosvg

from engine.errors import CelticError

__all__ = ["MAX_PNG_WIDTH", "render_png"]

#: Largest pixel width :func:`render_png` accepts (memory and time bound for the service).
MAX_PNG_WIDTH = 4096


def render_png(svg: str, size: int, *, background: str | None = None) -> bytes:
    """Rasterise an SVG document to PNG bytes.

    Args:
        svg: an SVG document, e.g. from :func:`engine.render.render_svg`.
        size: pixel width of the image, ``1 <= size <= MAX_PNG_WIDTH``; the height
            follows the document's aspect ratio.
        background: a colour under the whole image (for documents that draw no
            background of their own, such as line art); None: transparent.

    Returns:
        The PNG file's bytes; the same document and size give the same bytes.

    Raises:
        CelticError: (a ``ValueError``) if ``size`` is not an int in range.
    """
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= MAX_PNG_WIDTH:
        raise CelticError(f"PNG width must be an int in 1..{MAX_PNG_WIDTH}, got {size!r}")
    return cairosvg.svg2png(bytestring=svg.encode("utf-8"), output_width=size,
                            background_color=background)
