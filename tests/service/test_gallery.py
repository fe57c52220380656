"""Every committed gallery document renders as-is through ``POST /v1/render``.

The document beside each picture in ``docs/gallery/`` is exactly what a client
sends; the answer must match the committed picture (RMS comparator; re-record
with ``pytest --store-golden``), so the gallery never drifts from the engine.
"""

from __future__ import annotations

import json
from pathlib import Path

import httpx
import pytest

from tests.golden.compare import FAILURES, assert_png_matches

GALLERY = Path(__file__).resolve().parents[2] / "docs" / "gallery"
DOCUMENTS = sorted(GALLERY.glob("*.json"))
#: The longer side of the committed pictures, in pixels.
SIZE = 720


def test_the_gallery_has_the_reproductions_the_issue_asks_for() -> None:
    kinds = [json.loads(p.read_text())["kind"] for p in DOCUMENTS]
    assert "compositions" in kinds and "guide-curves" in kinds and "designs" in kinds
    assert len(DOCUMENTS) >= 4


@pytest.mark.golden
@pytest.mark.parametrize("path", DOCUMENTS, ids=[p.stem for p in DOCUMENTS])
def test_gallery_document_renders_as_committed(client: httpx.Client, path: Path) -> None:
    doc = json.loads(path.read_text())
    answer = client.post("/v1/render", params={"format": "png", "size": SIZE}, json=doc)
    assert answer.status_code == 200, answer.text
    assert_png_matches(path.stem, answer.content, references=GALLERY, failures=FAILURES)
