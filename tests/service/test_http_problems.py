"""Bad input over real HTTP: every answer a problem document naming field and limit."""

from __future__ import annotations

import uuid
from collections.abc import Iterator

import httpx
import pytest

from tests.service.conftest import GRID, create, problem


def field(body: dict, name: str, where: str | None = None) -> dict:
    """The entry naming ``name``: a JSON pointer into the body, or with ``where`` a
    query parameter, header or path parameter (its ``in``)."""
    matches = [e for e in body.get("errors", []) if e["field"] == name]
    assert matches, body
    assert matches[0].get("in") == where, matches[0]
    return matches[0]


def test_400_malformed_json(client: httpx.Client) -> None:
    r = client.post("/v1/designs", content=b'{"name": "x", ',
                    headers={"Content-Type": "application/json"})
    assert "not valid JSON" in problem(r, 400)["detail"]


def test_404_unknown_id_and_route(client: httpx.Client) -> None:
    body = problem(client.get(f"/v1/designs/{uuid.uuid4()}"), 404)
    assert body["instance"].startswith("/v1/designs/")
    problem(client.get("/v1/nothing-here"), 404)


#: Methods a client may try on any path.
METHODS = ("GET", "POST", "PUT", "PATCH", "DELETE")


def _allow(r: httpx.Response) -> set[str]:
    return {m.strip() for m in r.headers["allow"].split(",")}


def _paths(client: httpx.Client) -> dict[str, set[str]]:
    """Every path of the API with its methods (the OpenAPI document's), plus the pages."""
    doc = client.get("/openapi.json").json()
    paths = {p.replace("{id}", str(uuid.uuid4())): {m.upper() for m in ops}
             for p, ops in doc["paths"].items()}
    # /v1/forms/{id} matches this path too (the id is checked after routing: a 422),
    # so its methods are allowed here as well.
    paths["/v1/forms/import-svg"] |= {m.upper() for m in doc["paths"]["/v1/forms/{id}"]}
    for page in ("/gallery", "/gallery/icon.svg", "/docs", "/redoc"):
        paths[page] = {"GET"}
    paths["/openapi.json"] = {"GET", "HEAD"}  # FastAPI's own, a Starlette route: HEAD too
    return paths


def test_405_names_the_allowed_methods_on_every_path(client: httpx.Client) -> None:
    r = client.delete("/v1/designs")
    problem(r, 405)
    assert _allow(r) == {"GET", "POST", "OPTIONS"}
    for path, methods in _paths(client).items():
        for wrong in sorted(set(METHODS) - methods)[:2]:
            r = client.request(wrong, path)
            body = problem(r, 405)
            assert body["type"] == "/problems/method-not-allowed"
            assert _allow(r) == methods | {"OPTIONS"}, (wrong, path)
            assert wrong in body["detail"]


def test_options_answers_the_allowed_methods(client: httpx.Client) -> None:
    for path, methods in _paths(client).items():
        r = client.options(path)
        assert r.status_code == 204 and not r.content, (path, r.text)
        assert _allow(r) == methods | {"OPTIONS"}, path
    problem(client.options("/v1/nothing-here"), 404)
    problem(client.request("PURGE", "/v1/nothing-here"), 404)


def test_412_and_428_on_update(client: httpx.Client) -> None:
    id_ = create(client).json()["id"]
    doc = {"name": "x", "genotype": GRID}
    body = problem(client.put(f"/v1/designs/{id_}", json=doc), 428)
    assert field(body, "If-Match", "header")["message"] == "missing"
    body = problem(client.patch(f"/v1/designs/{id_}", json={"name": "y"}), 428)
    for stale in ('"2"', 'W/"1"', "garbage"):
        r = client.put(f"/v1/designs/{id_}", json=doc, headers={"If-Match": stale})
        body = problem(r, 412)
        assert field(body, "If-Match", "header")["limit"] == '"1"'
        assert r.headers["etag"] == '"1"'
    assert client.put(f"/v1/designs/{id_}", json=doc,
                      headers={"If-Match": '"7", "1"'}).status_code == 200
    assert client.put(f"/v1/designs/{id_}", json=doc, headers={"If-Match": "*"}).json()[
        "version"] == 3


def test_413_from_content_length(client: httpx.Client) -> None:
    big = b'{"name": "' + b"x" * (2**20) + b'"}'
    body = problem(client.post("/v1/designs", content=big,
                               headers={"Content-Type": "application/json"}), 413)
    assert field(body, "")["limit"] == 2**20  # "": the pointer to the whole body


def test_413_while_streaming_a_chunked_body(client: httpx.Client) -> None:
    def chunks() -> Iterator[bytes]:
        yield b'{"name": "'
        for _ in range(20):
            yield b"x" * 65536
        yield b'"}'

    r = client.post("/v1/designs", content=chunks(), headers={"Content-Type": "application/json"})
    assert r.request.headers["transfer-encoding"] == "chunked"
    assert field(problem(r, 413), "")["limit"] == 2**20


def test_415_not_json(client: httpx.Client) -> None:
    r = client.post("/v1/designs", content=b"name=x", headers={"Content-Type": "text/plain"})
    assert field(problem(r, 415), "Content-Type", "header")["limit"] == "application/json"


@pytest.mark.parametrize(
    ("doc", "name", "limit"),
    [
        ({"name": "x", "genotype": {"grid": {"width": 201, "height": 2}}},
         "/genotype/grid/width", 200),
        ({"name": "x", "genotype": {"grid": {"width": 0, "height": 2}}},
         "/genotype/grid/width", 1),
        ({"name": "x" * 201, "genotype": GRID}, "/name", 200),
        ({"name": "x", "tags": [f"t{i}" for i in range(33)], "genotype": GRID}, "/tags", 32),
        ({"name": "x", "tags": ["t" * 65], "genotype": GRID}, "/tags/0", 64),
        ({"name": "x", "genotype": {**GRID, "style": {"gap": 0.5}}}, "/genotype/style/gap", 0.2),
        ({"name": "x", "genotype": {**GRID, "colour": "red"}}, "/genotype/colour", None),
        ({"name": "x", "genotype": {"grid": {"width": 3, "height": 3,
                                             "breaks": [{"at": [2, 2]}]}}},
         "/genotype/grid/breaks/0/at", None),
        ({"name": "x", "genotype": {**GRID, "a/b~c": 1}}, "/genotype/a~1b~0c", None),
        # a validator's ValueError: its message without pydantic's "Value error, "
        ({"name": "x", "genotype": {**GRID, "style": {"cord_width": 0.42, "gap": 0.1}}},
         "/genotype/style", None),
        ({"genotype": GRID}, "/name", None),
    ],
)
def test_422_names_field_and_limit(client: httpx.Client, doc: dict, name: str, limit) -> None:
    body = problem(client.post("/v1/designs", json=doc), 422)
    err = field(body, name)
    assert err.get("limit") == limit
    assert body["detail"].startswith(f"{name}: ")
    assert not err["message"].startswith(("Value error", "Assertion failed")), err


def test_422_query_limits(client: httpx.Client) -> None:
    id_ = create(client).json()["id"]
    body = problem(client.get(f"/v1/designs/{id_}/render.png", params={"size": 5000}), 422)
    assert field(body, "size", "query")["limit"] == 4096
    assert body["detail"].startswith("size: ")
    body = problem(client.post("/v1/render", params={"size": 8, "format": "png"},
                               json={"kind": "designs", "genotype": GRID}), 422)
    assert field(body, "size", "query")["limit"] == 16
    body = problem(client.get("/v1/designs", params={"cursor": "not-a-cursor"}), 422)
    field(body, "cursor", "query")
    body = problem(client.get("/v1/designs", params={"limit": 101}), 422)
    assert field(body, "limit", "query")["limit"] == 100
    field(problem(client.get("/v1/designs/not-a-uuid"), 422), "id", "path")


def test_patch_is_validated_again(client: httpx.Client) -> None:
    id_ = create(client).json()["id"]
    r = client.patch(f"/v1/designs/{id_}", json={"genotype": {"grid": {"height": 999}}},
                     headers={"If-Match": '"1"'})
    assert field(problem(r, 422), "/genotype/grid/height")["limit"] == 200
    r = client.patch(f"/v1/designs/{id_}", json={"name": None}, headers={"If-Match": '"1"'})
    field(problem(r, 422), "/name")
    assert client.get(f"/v1/designs/{id_}").json()["version"] == 1


def test_pointers_leave_out_the_tags_of_unions(client: httpx.Client) -> None:
    # The render body is told apart by "kind", guide curves and composition elements by
    # "type": pydantic puts the tag in the location, the pointer follows the document.
    spline = {"type": "spline", "points": [[0, 0]]}
    body = problem(client.post("/v1/render", json={"kind": "guide-curves",
                                                   "genotype": spline}), 422)
    field(body, "/genotype/points")
    elements = [{"type": "guide", "guide": spline},
                {"type": "design", "design": {"grid": {"width": 0, "height": 2}}, "colour": 1}]
    body = problem(client.post("/v1/compositions", json={
        "name": "x", "genotype": {"elements": elements}}), 422)
    field(body, "/genotype/elements/0/guide/points")
    assert field(body, "/genotype/elements/1/design/grid/width")["limit"] == 1
    field(body, "/genotype/elements/1/colour")
    id_ = client.post("/v1/guide-curves", json={"name": "s", "genotype": {
        "type": "spline", "points": [[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]]}}).json()["id"]
    r = client.patch(f"/v1/guide-curves/{id_}", json={"genotype": {"degree": 9}},
                     headers={"If-Match": "*"})
    field(problem(r, 422), "/genotype/degree")


def test_headers_are_named_with_in_header(client: httpx.Client) -> None:
    r = client.post("/v1/jobs", json={}, headers={"Idempotency-Key": "k" * 256})
    assert field(problem(r, 422), "Idempotency-Key", "header")["limit"] == 255
