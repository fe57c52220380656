"""Sleeves and forms over real HTTP: built-ins, read-only, copies, renders, SVG import."""

from __future__ import annotations

import httpx
import pytest

from engine.elements.builtins import builtin_form
from engine.elements.render import form_to_svg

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
