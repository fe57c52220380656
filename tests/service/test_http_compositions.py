"""Compositions over real HTTP: stored references resolved, crossings solved, conflicts named."""

from __future__ import annotations

import json
from pathlib import Path

import httpx

from tests.engine.composition_support import PLAIN_DESIGN, self_tangle
from tests.service.conftest import create, problem

PNG = b"\x89PNG\r\n\x1a\n"
DEFECTS = Path(__file__).resolve().parents[1] / "defects"


def _plait_with_serpent(**options: str) -> dict:
    """Defect 24: a serpent on a golden spiral whose tail coils inside a 4 × 4 plait, so
    every cord of the plait meets an odd number of crossings: no alternating solution."""
    doc = json.loads((DEFECTS / "24-comp-plait-with-serpent-on-spiral.json").read_text())
    return {**doc["genotype"], **options}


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
    body = answer.json()
    assert body["type"].endswith("compositionconflict")
    fields = {e["field"] for e in body["errors"]}
    assert fields == {"/genotype/elements/0", "/genotype/elements/1", "/genotype/elements/2"}
    by_element = {e["element"]: e for e in body["errors"]}
    assert "together with elements [1, 2]" in by_element[0]["message"]
    # A meets B at two sites (y = 0); C meets B once, between them.
    assert len(by_element[0]["sites"]) == 2 and {y for _, y in by_element[0]["sites"]} == {0}
    assert len(by_element[1]["sites"]) == 3 and len(by_element[2]["sites"]) == 1


def test_a_tangle_beside_a_plain_design_is_named_alone(client: httpx.Client) -> None:
    # The tangle crosses the design and ends inside one of its cords; the design solves
    # on its own, the tangle does not: only the tangle is named.
    genotype = {"elements": [PLAIN_DESIGN, self_tangle((1, 1))]}
    body = problem(client.post("/v1/compositions", json={"name": "x", "genotype": genotype}),
                   422)
    assert body["type"] == "/problems/compositionconflict"
    [entry] = body["errors"]
    assert entry["field"] == "/genotype/elements/1" and entry["element"] == 1
    assert "on its own" in entry["message"]
    assert len(entry["sites"]) >= 2 and all(len(xy) == 2 for xy in entry["sites"])
    assert body["detail"].startswith("element 1 has no alternating solution on its own")


def test_unknown_references_are_422(client: httpx.Client) -> None:
    ghost = "00000000-0000-4000-8000-000000000000"
    comp = {"elements": [{"type": "design", "design_id": ghost}]}
    answer = client.post("/v1/compositions", json={"name": "x", "genotype": comp})
    assert answer.status_code == 422
    assert answer.json()["errors"][0]["field"] == "/genotype/elements/0/design_id"


def test_a_tangle_without_an_alternating_solution_is_refused_by_default(
        client: httpx.Client) -> None:
    for answer in (
        client.post("/v1/compositions", json={"name": "d24", "genotype": _plait_with_serpent()}),
        client.post("/v1/render", json={"kind": "compositions",
                                        "genotype": _plait_with_serpent(alternation="strict")}),
    ):
        body = problem(answer, 422)
        assert body["type"] == "/problems/compositionconflict"
        assert {e["element"] for e in body["errors"]} == {0, 1}


def test_asked_to_it_draws_the_tangle_with_the_fewest_non_alternating_crossings(
        client: httpx.Client) -> None:
    genotype = _plait_with_serpent(alternation="fewest-non-alternating")
    made = client.post("/v1/compositions", json={"name": "d24 drawn", "genotype": genotype})
    assert made.status_code == 201, made.text
    url = made.headers["location"]
    info = client.get(f"{url}/info").json()
    assert info["alternation"] == "fewest-non-alternating"
    # Each of the plait's four cords meets an odd number of crossings: four at least,
    # and the solver proves four enough.
    assert info["non_alternating"] == 4 and info["non_alternating_minimal"] is True
    sites = info["non_alternating_sites"]
    assert len(sites) == 4 and all(0 < x < 4 and 0 < y < 4 for x, y in sites)
    png = client.get(f"{url}/render.png", params={"size": 300})
    assert png.status_code == 200 and png.content.startswith(PNG)
    # A composition that alternates reports none, whichever the mode.
    for mode in ("strict", "fewest-non-alternating"):
        plain = client.post("/v1/compositions", json={
            "name": "plain", "genotype": {"elements": [PLAIN_DESIGN], "alternation": mode}})
        info = client.get(f"{plain.headers['location']}/info").json()
        assert (info["non_alternating"], info["non_alternating_sites"]) == (0, [])
        assert info["non_alternating_minimal"] is True and info["alternation"] == mode


def test_a_form_wider_than_its_guide_turns_is_refused_naming_the_arc_length(
        client: httpx.Client) -> None:
    # tests/defects/14-comp-bird-on-triskele-lines: the built-in bird round the whole
    # triskele drew its lines folded in the whorls' eyes while reporting 0 crossings.
    doc = json.loads((DEFECTS / "14-comp-bird-on-triskele-lines.json").read_text())
    stored = client.post("/v1/compositions", json={"name": "bird", "genotype": doc["genotype"]})
    rendered = client.post("/v1/render", json=doc)
    for answer in (stored, rendered):
        body = problem(answer, 422)
        assert body["type"] == "/problems/formfolderror"
        [entry] = body["errors"]
        assert entry["field"] == "/genotype/elements/0" and entry["element"] == 0
        assert entry["limit"] == entry["radius"] < entry["half_width"]
        assert any(a < 43.5 < b for a, b in entry["arc_length"])
        assert entry["message"].startswith("form 'bird' is wider than its guide turns")
        assert body["detail"].startswith("elements[0]: form 'bird'")
    doc["genotype"]["elements"][0]["scale"] = 0.2  # small enough to narrow into the eyes
    made = client.post("/v1/compositions",
                       json={"name": "small bird", "genotype": doc["genotype"]})
    assert made.status_code == 201, made.text
    info = client.get(f"{made.headers['location']}/info").json()
    assert info["crossings"] == 0 and info["strands"] == 1


def test_two_heads_that_overlap_are_refused_naming_both_elements(
        client: httpx.Client) -> None:
    # tests/defects/17-docs-04-tangle (the README's gallery 04 as it was): one serpent's
    # snout lay on another's head, behind its eye.
    doc = json.loads((DEFECTS / "17-docs-04-tangle.json").read_text())
    body = problem(client.post("/v1/render", json=doc), 422)
    assert body["type"] == "/problems/overlapconflict"
    assert body["detail"].startswith("the heads of elements 1 and 3 overlap at (4.39, 2.28)")
    by_element = {e["element"]: e for e in body["errors"]}
    assert set(by_element) == {1, 3}
    for e, entry in by_element.items():
        assert entry["field"] == f"/genotype/elements/{e}"
        assert entry["message"] == f"its head overlaps the head of element {4 - e}"
        [(x, y)] = entry["sites"]
        assert abs(x - 4.39) < 0.01 and abs(y - 2.28) < 0.01
