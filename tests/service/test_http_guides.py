"""Guide curves over real HTTP: every type stores and renders; mirror guides resolve."""

from __future__ import annotations

import httpx
import pytest

from tests.service.conftest import create

PNG = b"\x89PNG\r\n\x1a\n"

GUIDES = [
    {"type": "curvature", "kappa": [0.0, 1.5, 0.0, -1.5, 0.0], "length": 8.0},
    {"type": "spline", "points": [[0, 0], [2, 3], [4, -1], [6, 2]]},
    {"type": "polyline", "points": [[0, 0], [1, 1.2], [2, 0.8], [3, 2], [4, 1.5]],
     "smoothing": 0.3},
    {"type": "lattice", "width": 6, "height": 4, "steps": 30, "seed": 7, "random_moves": 0.3,
     "closed": True},
    {"type": "spiral", "form": "triskele", "turns": 1.25, "scale": 6},
]


@pytest.mark.parametrize("genotype", GUIDES, ids=[g["type"] for g in GUIDES])
def test_each_type_stores_renders_and_describes(client: httpx.Client, genotype: dict) -> None:
    made = client.post("/v1/guide-curves", json={"name": genotype["type"], "genotype": genotype})
    assert made.status_code == 201, made.text
    url = made.headers["location"]
    info = client.get(f"{url}/info").json()
    assert info["type"] == genotype["type"] and info["length"] > 0 and info["crossings"] >= 0
    png = client.get(f"{url}/thumbnail.png")
    assert png.status_code == 200 and png.content.startswith(PNG)


def test_mirror_guide_resolves_a_stored_design(client: httpx.Client) -> None:
    design = create(client, "plait", genotype={"grid": {"width": 2, "height": 3}}).json()
    guide = {"type": "mirror", "design_id": design["id"], "cord": 0}
    made = client.post("/v1/guide-curves", json={"name": "mirror", "genotype": guide})
    assert made.status_code == 201, made.text
    assert made.json()["genotype"]["design_id"] == design["id"]  # stored as a reference
    info = client.get(f"{made.headers['location']}/info").json()
    assert info["closed"] and info["crossings"] == 7  # the 2 × 3 plait's single cord
    missing = dict(guide, design_id="00000000-0000-4000-8000-000000000000")
    answer = client.post("/v1/guide-curves", json={"name": "x", "genotype": missing})
    assert answer.status_code == 422
    assert answer.json()["errors"][0]["field"] == "/genotype/design_id"


def test_bad_guides_name_the_field(client: httpx.Client) -> None:
    bad = {"type": "spline", "points": [[0, 0]]}
    answer = client.post("/v1/render", json={"kind": "guide-curves", "genotype": bad})
    assert answer.status_code == 422
    assert answer.json()["errors"][0]["field"].startswith("/genotype/")
    assert "points" in answer.json()["errors"][0]["field"]


def test_an_open_tangle_is_stored_but_its_band_conflicts(client: httpx.Client) -> None:
    # Found by seed: an open walk whose self-crossings admit no alternation.
    tangle = {"type": "lattice", "width": 6, "height": 4, "steps": 30, "seed": 7,
              "random_moves": 0.3}
    made = client.post("/v1/guide-curves", json={"name": "tangle", "genotype": tangle})
    assert made.status_code == 201
    answer = client.get(f"{made.headers['location']}/render.svg")
    assert answer.status_code == 422
    problem = answer.json()
    assert problem["type"].endswith("crossingconflict") and "intersections" in problem["detail"]
