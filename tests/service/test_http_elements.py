"""Sleeves and forms over real HTTP: built-ins, read-only, copies, renders, SVG import
and its limits."""

from __future__ import annotations

import re
from pathlib import Path

import httpx
import pytest

from engine.elements import svg_limits
from engine.elements.builtins import builtin_form
from engine.elements.render import form_to_svg
from tests.engine.line_art_support import apex_angle_deg, mirror_error, preview_lines

PNG = b"\x89PNG\r\n\x1a\n"


def _builtin(client: httpx.Client, kind: str, name: str) -> dict:
    page = client.get(f"/v1/{kind}", params={"tag": "builtin", "limit": 100}).json()
    (doc,) = [d for d in page["data"] if d["name"] == name]
    return doc


def test_builtins_are_listed_on_a_fresh_database(client: httpx.Client) -> None:
    sleeves = {d["name"] for d in client.get("/v1/sleeves?limit=100").json()["data"]}
    assert {"plain-cord", "chevron-left", "chevron-right", "double-line"} <= sleeves
    forms = client.get("/v1/forms?limit=100").json()["data"]
    assert {"serpent", "bird"} <= {d["name"] for d in forms}
    assert all(d["builtin"] for d in forms if d["name"] in ("serpent", "bird"))


@pytest.mark.parametrize(("kind", "name"), [("forms", "serpent"), ("sleeves", "chevron-left")])
def test_builtins_are_read_only_and_can_be_copied(client: httpx.Client, kind: str,
                                                   name: str) -> None:
    doc = _builtin(client, kind, name)
    url = f"/v1/{kind}/{doc['id']}"
    headers = {"If-Match": f'"{doc["version"]}"'}
    for answer in (
        client.put(url, json={"name": "mine", "genotype": doc["genotype"]}, headers=headers),
        client.patch(url, json={"name": "mine"}, headers=headers),
        client.delete(url),
    ):
        assert answer.status_code == 409
        assert answer.headers["content-type"].startswith("application/problem+json")
        assert "built in" in answer.json()["detail"]
    copy = client.post(f"/v1/{kind}", json={"name": f"my {name}", "genotype": doc["genotype"]})
    assert copy.status_code == 201 and copy.json()["builtin"] is False
    assert client.delete(f"/v1/{kind}/{copy.json()['id']}").status_code == 204
    assert client.get(url).json()["name"] == name  # the built-in is untouched


@pytest.mark.parametrize(("kind", "name"), [("forms", "bird"), ("sleeves", "double-line")])
def test_element_info_and_renders(client: httpx.Client, kind: str, name: str) -> None:
    doc = _builtin(client, kind, name)
    info = client.get(f"/v1/{kind}/{doc['id']}/info").json()
    assert info["name"] == name and info["lines"] == info["exterior"] + info["interior"] > 0
    svg = client.get(f"/v1/{kind}/{doc['id']}/render.svg")
    assert svg.status_code == 200 and svg.text.lstrip().startswith("<svg")
    png = client.get(f"/v1/{kind}/{doc['id']}/thumbnail.png")
    assert png.status_code == 200 and png.content.startswith(PNG)
    again = client.post("/v1/render", params={"format": "png", "size": 200},
                        json={"kind": kind, "genotype": doc["genotype"]})
    assert again.status_code == 200 and again.content.startswith(PNG)


def test_import_svg_round_trip(client: httpx.Client) -> None:
    serpent = builtin_form("serpent")
    answer = client.post("/v1/forms/import-svg", params={"name": "drawn serpent"},
                         content=form_to_svg(serpent).encode(),
                         headers={"content-type": "image/svg+xml"})
    assert answer.status_code == 201, answer.text
    doc = answer.json()
    assert answer.headers["location"] == f"/v1/forms/{doc['id']}"
    assert doc["genotype"]["symmetry"]["length"] == pytest.approx(serpent.length, rel=1e-3)
    assert len(doc["genotype"]["lines"]) >= len(serpent.lines) - 2
    assert client.get(f"/v1/forms/{doc['id']}/render.svg").status_code == 200


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ('<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY a "aaaa">]><svg>&a;</svg>', "entit"),
        ('<svg xmlns="http://www.w3.org/2000/svg"><script>alert(1)</script></svg>', "script"),
        ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
         '<image xlink:href="http://127.0.0.1:9/x.png"/></svg>', "image"),
        ("not xml at all", "XML"),
    ],
)
def test_hostile_svg_is_refused(client: httpx.Client, body: str, expected: str) -> None:
    answer = client.post("/v1/forms/import-svg", content=body.encode(),
                         headers={"content-type": "image/svg+xml"})
    assert answer.status_code == 422
    assert expected.lower() in answer.json()["detail"].lower()


def test_import_wants_svg_and_a_bounded_body(client: httpx.Client) -> None:
    wrong = client.post("/v1/forms/import-svg", content=b"<svg/>",
                        headers={"content-type": "application/json"})
    assert wrong.status_code == 415 and wrong.json()["errors"][0]["field"] == "Content-Type"
    big = client.post("/v1/forms/import-svg", content=b"<svg>" + b" " * (2 << 20) + b"</svg>",
                      headers={"content-type": "image/svg+xml"})
    assert big.status_code == 413


def _nested(levels: int) -> bytes:
    groups = levels - 2  # the root <svg> is level 1, the skeleton the last
    return ('<svg xmlns="http://www.w3.org/2000/svg">' + "<g>" * groups
            + '<path id="symmetry" d="M0 0 L10 0"/>' + "</g>" * groups + "</svg>").encode()


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        # 28 KB: was a 500 (RecursionError walking the tree)
        (_nested(4001), "more than 64 levels deep; the limit is 64"),
        # 700 KB: was a closed connection with no answer
        (_nested(100_000), "more than 64 levels deep; the limit is 64"),
        (b'<svg xmlns="http://www.w3.org/2000/svg"><path id="symmetry" d="M0 0 L10 0"/>'
         b'<path class="interior" d="M1 1 Q1e308 1e308 9 1"/></svg>', "beyond ±1e+09"),
        (b'<svg xmlns="http://www.w3.org/2000/svg"><g transform="scale(0)">'
         b'<path id="symmetry" d="M0 0 L10 0"/></g></svg>', "singular"),
        (b'<svg xmlns="http://www.w3.org/2000/svg"><path id="symmetry" d="M0 0 L10 0"/>'
         b'<path class="interior" d="M1 1 L9 1 z 5"/></svg>', "after a closepath"),
    ],
    ids=["4000 levels", "100000 levels", "1e308", "scale(0)", "z 5"],
)
def test_svg_beyond_the_importer_limits_is_a_422(client: httpx.Client, body: bytes,
                                                 expected: str) -> None:
    answer = client.post("/v1/forms/import-svg", content=body,
                         headers={"content-type": "image/svg+xml"})
    assert answer.status_code == 422, answer.text
    assert answer.headers["content-type"] == "application/problem+json"
    assert expected in answer.json()["detail"]
    assert client.get("/healthz").status_code == 200  # and the server is still there


def test_an_svg_refused_for_a_limit_names_it_in_its_errors(client: httpx.Client) -> None:
    answer = client.post("/v1/forms/import-svg", content=_nested(100),
                         headers={"content-type": "image/svg+xml"})
    (error,) = answer.json()["errors"]
    assert error["field"] == "" and error["limit"] == svg_limits.MAX_DEPTH  # the whole body


def test_the_import_description_states_every_limit(client: httpx.Client) -> None:
    # The endpoint's description writes the limits out for API readers: each must name
    # a constant of engine.elements.svg_limits with the value it has now.
    spec = client.get("/openapi.json").json()
    text = spec["paths"]["/v1/forms/import-svg"]["post"]["description"]
    names = [n for n in svg_limits.__all__ if n.startswith("MAX_")]
    assert len(names) >= 10
    for name in names:
        stated = re.search(rf"`{name}` \(([0-9.e+]+)", text)
        assert stated, f"{name} is not in the description"
        assert float(stated.group(1)) == getattr(svg_limits, name), name


def test_an_imported_drawing_comes_back_as_drawn(client: httpx.Client) -> None:
    # 23-imported-fish.svg, through the import endpoint, the store and the form's render:
    # the lens was previewed as an S-shaped wave and its V as an arc.
    fish = Path(__file__).resolve().parents[1] / "defects" / "23-imported-fish.svg"
    answer = client.post("/v1/forms/import-svg", params={"name": "fish"},
                         content=fish.read_bytes(), headers={"content-type": "image/svg+xml"})
    assert answer.status_code == 201, answer.text
    doc = answer.json()
    assert doc["genotype"]["symmetry"]["points"] == [[0.0, 0.0], [85.0, 0.0]]
    assert [ln["corners"] for ln in doc["genotype"]["lines"]] == [[], [], [1]]
    svg = client.get(f"/v1/forms/{doc['id']}/render.svg")
    assert svg.status_code == 200
    lines = preview_lines(svg.text)
    upper, lower = lines["exterior"]
    assert mirror_error(upper, lower, upper[0], upper[-1]) < 0.1  # of 85: about a line
    (v,) = lines["interior"]
    assert apex_angle_deg(v, reach=0.05) == pytest.approx(118.07, abs=0.5)  # as drawn
    png = client.get(f"/v1/forms/{doc['id']}/render.png", params={"size": 400})
    assert png.status_code == 200 and png.content.startswith(PNG)
