"""Golden-picture comparator: SVG canonicalised and diffed, PNG by RMS difference.

References live in ``tests/golden/references/`` as ``{name}.svg`` and
``{name}.png``; re-record them with ``pytest --store-golden`` (see
``tests/conftest.py``). On a PNG mismatch the actual image, the reference and an
amplified difference image are written to ``tests/golden/failures/``
(git-ignored); on an SVG mismatch the actual document is.

Use from any test::

    from tests.golden.compare import assert_png_matches, assert_svg_matches

    assert_svg_matches("two-circles", svg)
    assert_png_matches("two-circles", render_png(svg, 600))
"""

from __future__ import annotations

import difflib
import io
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

__all__ = [
    "FAILURES",
    "PNG_RMS_THRESHOLD",
    "REFERENCES",
    "SVG_TOLERANCE",
    "assert_png_matches",
    "assert_svg_matches",
    "canonical_svg",
    "png_rms",
    "set_store",
]

REFERENCES = Path(__file__).parent / "references"
FAILURES = Path(__file__).parent / "failures"
#: RMS difference (0..255 per channel) above which two PNGs differ: well above
#: cairo antialiasing noise between versions, far below a shift of one pixel.
PNG_RMS_THRESHOLD = 2.0
#: Largest difference of one number (cell units) between matching SVG documents.
SVG_TOLERANCE = 1e-3

_NUMBER = re.compile(r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_store = False


def set_store(flag: bool) -> None:
    """Record references instead of comparing (set by ``--store-golden``)."""
    global _store
    _store = bool(flag)


def canonical_svg(svg: str, decimals: int = 3) -> list[str]:
    """One line per element: tag, sorted attributes, numbers rounded to ``decimals``.

    Namespaces are dropped from tag names; text is kept (stripped), so the
    result does not depend on attribute order, whitespace or the last digits.
    """
    root = ET.fromstring(svg.encode("utf-8"))
    lines = []
    for el in root.iter():
        tag = el.tag.rsplit("}", 1)[-1]
        attrs = " ".join(
            f'{k.rsplit("}", 1)[-1]}="{_round_numbers(v, decimals)}"'
            for k, v in sorted(el.attrib.items())
        )
        text = (el.text or "").strip()
        lines.append(f"<{tag} {attrs}>{_round_numbers(text, decimals)}".rstrip())
    return lines


def _round_numbers(text: str, decimals: int) -> str:
    def fix(match: re.Match[str]) -> str:
        return f"{round(float(match.group()), decimals) + 0.0:.{decimals}f}"

    return _NUMBER.sub(fix, " ".join(text.split()))


def _close(a: str, b: str, tol: float) -> bool:
    """Same text apart from numbers, and every number within ``tol``."""
    if _NUMBER.sub("#", a) != _NUMBER.sub("#", b):
        return False
    xa = np.array([float(v) for v in _NUMBER.findall(a)])
    xb = np.array([float(v) for v in _NUMBER.findall(b)])
    return xa.shape == xb.shape and bool(np.all(np.abs(xa - xb) <= tol))


def _recorded(ref_path: Path, data: bytes, store: bool | None) -> bool:
    """Record ``data`` as the reference when storing (True: nothing to compare).

    Raises:
        AssertionError: when comparing and there is no reference to compare with.
    """
    if _store if store is None else store:
        ref_path.parent.mkdir(parents=True, exist_ok=True)
        ref_path.write_bytes(data)
        return True
    if not ref_path.exists():
        raise AssertionError(
            f"no golden reference {ref_path}; record it with pytest --store-golden"
        )
    return False


def assert_svg_matches(
    name: str,
    svg: str,
    *,
    tol: float = SVG_TOLERANCE,
    references: Path = REFERENCES,
    failures: Path = FAILURES,
    store: bool | None = None,
) -> None:
    """Compare ``svg`` with the reference ``{name}.svg`` (or record it with ``--store-golden``).

    ``store`` overrides ``--store-golden`` (True records, False compares).

    Raises:
        AssertionError: naming the first differing element, with a unified diff
            of the canonical forms.
    """
    ref_path = references / f"{name}.svg"
    if _recorded(ref_path, svg.encode("utf-8"), store):
        return
    want = canonical_svg(ref_path.read_text(encoding="utf-8"), decimals=6)
    got = canonical_svg(svg, decimals=6)
    bad = [i for i, (w, g) in enumerate(zip(want, got, strict=False)) if not _close(w, g, tol)]
    if not bad and len(want) == len(got):
        return
    failures.mkdir(parents=True, exist_ok=True)
    (failures / f"{name}.svg").write_text(svg, encoding="utf-8")
    first = bad[0] if bad else min(len(want), len(got))
    where = got[first][:80] if first < len(got) else "(missing element)"
    diff = difflib.unified_diff(
        [_short(x) for x in canonical_svg(ref_path.read_text(encoding="utf-8"))],
        [_short(x) for x in canonical_svg(svg)],
        "reference",
        "actual",
        lineterm="",
        n=1,
    )
    raise AssertionError(
        f"SVG {name!r} differs from {ref_path.name}: {len(bad)} element(s) beyond {tol}, "
        f"{len(got)} vs {len(want)} elements; first at element {first}: {where}\n"
        + "\n".join(list(diff)[:40])
        + f"\n(actual written to {failures / (name + '.svg')})"
    )


def _short(line: str, width: int = 160) -> str:
    return line if len(line) <= width else line[: width - 3] + "..."


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    with Image.open(io.BytesIO(png)) as im:
        return np.asarray(im.convert("RGBA"), dtype=np.float64)


def png_rms(a: bytes, b: bytes) -> float:
    """RMS difference of two PNGs over all pixels and RGBA channels (0..255); inf on sizes."""
    pa, pb = _pixels(a), _pixels(b)
    if pa.shape != pb.shape:
        return float("inf")
    return float(np.sqrt(np.mean((pa - pb) ** 2)))


def assert_png_matches(
    name: str,
    png: bytes,
    *,
    threshold: float = PNG_RMS_THRESHOLD,
    references: Path = REFERENCES,
    failures: Path = FAILURES,
    store: bool | None = None,
) -> None:
    """Compare ``png`` with the reference ``{name}.png`` by RMS difference.

    On failure writes ``{name}.actual.png``, ``{name}.expected.png`` and
    ``{name}.diff.png`` (absolute difference, amplified) to ``failures``.
    ``store`` overrides ``--store-golden`` (True records, False compares).

    Raises:
        AssertionError: if the sizes differ or the RMS exceeds ``threshold``.
    """
    ref_path = references / f"{name}.png"
    if _recorded(ref_path, png, store):
        return
    want = ref_path.read_bytes()
    rms = png_rms(want, png)
    if rms <= threshold:
        return
    from PIL import Image

    failures.mkdir(parents=True, exist_ok=True)
    (failures / f"{name}.actual.png").write_bytes(png)
    (failures / f"{name}.expected.png").write_bytes(want)
    pa, pb = _pixels(want), _pixels(png)
    detail = f"sizes {pa.shape[1]}×{pa.shape[0]} vs {pb.shape[1]}×{pb.shape[0]}"
    if pa.shape == pb.shape:
        diff = np.clip(np.abs(pa - pb)[..., :3].max(axis=2) * 4, 0, 255).astype(np.uint8)
        Image.fromarray(255 - diff).save(failures / f"{name}.diff.png")
        detail = f"RMS {rms:.2f} > {threshold}"
    raise AssertionError(
        f"PNG {name!r} differs from {ref_path.name}: {detail}; see {failures}/{name}.*.png"
    )
