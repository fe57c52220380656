"""Compositions over real HTTP: stored references resolved, crossings solved, conflicts named."""

from __future__ import annotations

import httpx

from tests.service.conftest import create

PNG = b"\x89PNG\r\n\x1a\n"


def _serpent_id(client: httpx.Client) -> str:
    forms = client.get("/v1/forms", params={"tag": "builtin", "limit": 100}).json()["data"]
    return next(f["id"] for f in forms if f["name"] == "serpent")


def test_a_serpent_on_a_stored_knot_cord(client: httpx.Client) -> None:
    # A 3 × 4 grid has a single cord, which crosses itself 17 times.
    design = create(client, "3x4", genotype={"grid": {"width": 3, "height": 4}}).json()
    guide = client.post("/v1/guide-curves", json={
        "name": "cord", "genotype": {"type": "mirror", "design_id": design["id"], "cord": 0}})
    assert guide.status_code == 201, guide.text
    comp = {"elements": [{"type": "form", "form_id": _serpent_id(client),
                          "guide_id": guide.json()["id"], "scale": 0.6}]}
    made = client.post("/v1/compositions", json={"name": "serpent knot", "genotype": comp})
    assert made.status_code == 201, made.text
    url = made.headers["location"]
    info = client.get(f"{url}/info").json()
    assert info["elements"] == 1 and info["crossings"] > 0 and info["open"] == 1
    png = client.get(f"{url}/render.png", params={"size": 300})
    assert png.status_code == 200 and png.content.startswith(PNG)
    lines = dict(comp, style={"output": "lines"})
    # Stored references are resolved for unstored renders too; line art has no fills.
    svg = client.post("/v1/render", json={"kind": "compositions", "genotype": lines})
    assert svg.status_code == 200, svg.text
    assert "<path" in svg.text and 'fill="#' not in svg.text.split("<g", 1)[1]


def test_an_impossible_tangle_names_its_elements(client: httpx.Client) -> None:
    def polyline(points: list[list[float]]) -> dict:
        return {"type": "guide", "guide": {"type": "polyline", "points": points}}

    # A crosses B twice in a row; C cuts B between those two crossings.
    elements = [
        polyline([[0, 0], [10, 0]]),
        polyline([[2, -2], [3, 2], [5, 3], [7, 2], [8, -2]]),
        polyline([[5, 1], [5, 5]]),
    ]
    answer = client.post("/v1/compositions", json={"name": "tangle",
                                                   "genotype": {"elements": elements}})
    assert answer.status_code == 422, answer.text
    problem = answer.json()
    assert problem["type"].endswith("compositionconflict")
    fields = {e["field"] for e in problem["errors"]}
    assert fields == {"/genotype/elements/0", "/genotype/elements/1", "/genotype/elements/2"}


def test_unknown_references_are_422(client: httpx.Client) -> None:
    ghost = "00000000-0000-4000-8000-000000000000"
    comp = {"elements": [{"type": "design", "design_id": ghost}]}
    answer = client.post("/v1/compositions", json={"name": "x", "genotype": comp})
    assert answer.status_code == 422
    assert answer.json()["errors"][0]["field"] == "/genotype/elements/0/design_id"
