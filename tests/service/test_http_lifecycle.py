"""A design's whole life over real HTTP against ``celtic serve``."""

from __future__ import annotations

import json
import subprocess
import sys
import uuid

import httpx

from tests.service.conftest import GRID, create

PNG = b"\x89PNG\r\n\x1a\n"


def png_width(data: bytes) -> int:
    assert data[:8] == PNG
    return int.from_bytes(data[16:20], "big")


def test_healthz(client: httpx.Client) -> None:
    r = client.get("/healthz")
    assert r.status_code == 200 and r.json() == {"status": "ok", "database": "ok"}


def test_create_get_update_render_delete(client: httpx.Client) -> None:
    r = create(client, "Lindisfarne", ["panel", "test", "panel"])
    doc = r.json()
    id_ = doc["id"]
    assert uuid.UUID(id_).version == 4
    assert r.headers["location"] == f"/v1/designs/{id_}"
    assert r.headers["etag"] == '"1"'
    assert doc["version"] == 1 and doc["kind"] == "designs" and doc["tags"] == ["panel", "test"]
    assert doc["genotype"]["grid"] == {"width": 3, "height": 2, "breaks": []}
    assert doc["created_at"] == doc["updated_at"]

    got = client.get(f"/v1/designs/{id_}")
    assert got.status_code == 200 and got.json() == doc and got.headers["etag"] == '"1"'
    assert client.get(f"/v1/designs/{id_}", headers={"If-None-Match": '"1"'}).status_code == 304

    new = {"name": "Kells", "tags": ["book"], "genotype": {"grid": {"width": 4, "height": 4}}}
    assert client.put(f"/v1/designs/{id_}", json=new).status_code == 428
    assert client.put(f"/v1/designs/{id_}", json=new,
                      headers={"If-Match": '"9"'}).status_code == 412
    put = client.put(f"/v1/designs/{id_}", json=new, headers={"If-Match": '"1"'})
    assert put.status_code == 200, put.text
    assert put.headers["etag"] == '"2"' and put.json()["name"] == "Kells"
    assert put.json()["created_at"] == doc["created_at"]
    assert put.json()["updated_at"] > doc["updated_at"]

    patch = client.patch(
        f"/v1/designs/{id_}",
        content=json.dumps({"tags": None, "genotype": {"grid": {"breaks": [{"at": [4, 3]}]}}}),
        headers={"If-Match": '"2"', "Content-Type": "application/merge-patch+json"},
    )
    assert patch.status_code == 200, patch.text
    body = patch.json()
    assert body["version"] == 3 and body["tags"] == [] and body["name"] == "Kells"
    assert body["genotype"]["grid"] == {"width": 4, "height": 4,
                                        "breaks": [{"at": [4, 3], "mirror": None}]}

    info = client.get(f"/v1/designs/{id_}/info")
    assert info.status_code == 200
    cli = subprocess.run(
        [sys.executable, "-m", "service.cli", "info", "-", "--json"],
        input=json.dumps(body["genotype"]), capture_output=True, text=True, check=True,
    )
    assert info.json() == json.loads(cli.stdout)

    svg = client.get(f"/v1/designs/{id_}/render.svg")
    assert svg.status_code == 200 and svg.headers["content-type"] == "image/svg+xml"
    assert svg.text.lstrip().startswith("<") and "</svg>" in svg.text
    assert svg.headers["cache-control"] == "public, max-age=60"
    etag = svg.headers["etag"]
    assert len(etag) == 66  # a quoted sha256
    again = client.get(f"/v1/designs/{id_}/render.svg", headers={"If-None-Match": etag})
    assert again.status_code == 304 and again.headers["etag"] == etag

    png = client.get(f"/v1/designs/{id_}/render.png", params={"size": 300})
    assert png.status_code == 200 and png.headers["content-type"] == "image/png"
    assert png_width(png.content) == 300
    thumb = client.get(f"/v1/designs/{id_}/thumbnail.png")
    assert thumb.status_code == 200 and png_width(thumb.content) == 256

    assert client.delete(f"/v1/designs/{id_}", headers={"If-Match": '"1"'}).status_code == 412
    assert client.delete(f"/v1/designs/{id_}").status_code == 204
    for path in ("", "/info", "/render.svg", "/thumbnail.png"):
        gone = client.get(f"/v1/designs/{id_}{path}")
        assert gone.status_code == 404, path
        assert gone.headers["content-type"] == "application/problem+json"
    assert client.delete(f"/v1/designs/{id_}").status_code == 404


def test_list_pages_newest_first_and_filters_by_tag(client: httpx.Client) -> None:
    tag = f"page-{uuid.uuid4().hex[:8]}"
    ids = [create(client, f"n{i}", [tag, "odd" if i % 2 else "even"]).json()["id"]
           for i in range(7)]
    seen, cursor, pages = [], None, 0
    while True:
        params = {"tag": tag, "limit": 3, **({"cursor": cursor} if cursor else {})}
        page = client.get("/v1/designs", params=params).json()
        assert page["count"] == 7 and len(page["data"]) <= 3
        seen += [d["id"] for d in page["data"]]
        pages += 1
        cursor = page["next"]
        if cursor is None:
            break
    assert pages == 3 and seen == ids[::-1]
    odd = client.get("/v1/designs", params=[("tag", tag), ("tag", "odd")]).json()
    assert odd["count"] == 3 and {d["id"] for d in odd["data"]} == set(ids[1::2])
    assert client.get("/v1/designs", params={"limit": 101}).status_code == 422


def test_post_render_is_hash_addressed(client: httpx.Client) -> None:
    body = {"kind": "designs", "genotype": GRID}
    svg = client.post("/v1/render", params={"format": "svg"}, json=body)
    assert svg.status_code == 200 and svg.headers["content-type"] == "image/svg+xml"
    assert svg.headers["cache-control"] == "public, max-age=31536000, immutable"
    png = client.post("/v1/render", params={"format": "png", "size": 64}, json=body)
    assert png.status_code == 200 and png_width(png.content) == 64
    # Defaults spelled out are the same genotype: same hash, same cache entry.
    spelled = {"kind": "designs", "genotype": {**GRID, "flip": False}}
    same = client.post("/v1/render", params={"format": "png", "size": 64}, json=spelled)
    assert same.headers["etag"] == png.headers["etag"] != svg.headers["etag"]
    cached = client.post("/v1/render", params={"format": "png", "size": 64}, json=body,
                         headers={"If-None-Match": png.headers["etag"]})
    assert cached.status_code == 304


def test_openapi_and_docs(client: httpx.Client) -> None:
    spec = client.get("/openapi.json").json()
    assert "/v1/designs/{id}/thumbnail.png" in spec["paths"]
    assert "1048576 bytes" in spec["info"]["description"]
    width = spec["components"]["schemas"]["GridGenotype"]["properties"]["width"]
    assert width["maximum"] == 200
    assert client.get("/docs").status_code == 200
