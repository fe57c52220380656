"""The OpenAPI document: valid OpenAPI 3.1, and it says what the endpoints take and give."""

from __future__ import annotations

from typing import Any

import pytest
from openapi_spec_validator import OpenAPIV31SpecValidator

from service.app import create_app
from service.settings import Settings

BINARY = {"type": "string", "format": "binary"}


@pytest.fixture(scope="module")
def doc() -> dict[str, Any]:
    # Built in-process from the app (no database needed for that), as the server serves it.
    return create_app(Settings()).openapi()


def _responses(doc: dict[str, Any], path: str, method: str = "get") -> dict[str, Any]:
    return doc["paths"][path][method]["responses"]


def test_the_document_is_valid_openapi_3_1(doc: dict[str, Any]) -> None:
    assert doc["openapi"].startswith("3.1.")
    errors = [f"{'/'.join(map(str, e.absolute_path))}: {e.message}"
              for e in OpenAPIV31SpecValidator(doc).iter_errors()]
    assert errors == []


def test_no_openapi_3_2_keywords(doc: dict[str, Any]) -> None:
    def walk(node: Any) -> None:
        if isinstance(node, dict):
            assert "itemSchema" not in node, node
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(doc["paths"])


def test_the_svg_import_declares_its_svg_body(doc: dict[str, Any]) -> None:
    body = doc["paths"]["/v1/forms/import-svg"]["post"]["requestBody"]
    assert body["required"] is True
    assert list(body["content"]) == ["image/svg+xml"]
    assert body["content"]["image/svg+xml"]["schema"]["type"] == "string"


@pytest.mark.parametrize(("path", "method", "media"), [
    ("/v1/designs/{id}/render.svg", "get", ["image/svg+xml"]),
    ("/v1/designs/{id}/render.png", "get", ["image/png"]),
    ("/v1/designs/{id}/thumbnail.png", "get", ["image/png"]),
    ("/v1/compositions/{id}/render.png", "get", ["image/png"]),
    ("/v1/render", "post", ["image/svg+xml", "image/png"]),
])
def test_images_declare_their_content(doc: dict[str, Any], path: str, method: str,
                                      media: list[str]) -> None:
    content = _responses(doc, path, method)["200"]["content"]
    assert sorted(content) == sorted(media)
    for name, entry in content.items():
        schema = entry["schema"]
        assert schema == BINARY or (name == "image/svg+xml" and schema["type"] == "string")


def test_the_event_stream_is_a_string_with_its_payload_schema(doc: dict[str, Any]) -> None:
    content = _responses(doc, "/v1/jobs/{id}/events")["200"]["content"]
    stream = content["text/event-stream"]
    assert stream["schema"]["type"] == "string"
    assert "#/components/schemas/JobEvent" in stream["schema"]["description"]
    event = doc["components"]["schemas"]["JobEvent"]
    assert {"generation", "status", "awaiting_choice", "error"} <= set(event["properties"])


def test_a_full_job_queue_is_a_429_with_retry_after(doc: dict[str, Any]) -> None:
    answers = _responses(doc, "/v1/jobs", "post")
    assert "Retry-After" in answers["429"]["headers"]
    assert list(answers["429"]["content"]) == ["application/problem+json"]


def test_problems_locate_fields(doc: dict[str, Any]) -> None:
    entry = doc["components"]["schemas"]["FieldProblem"]["properties"]
    assert {"field", "in", "message", "limit"} <= set(entry)


def test_the_alternation_option_and_its_report_are_documented(doc: dict[str, Any]) -> None:
    schemas = doc["components"]["schemas"]
    option = schemas["CompositionGenotype"]["properties"]["alternation"]
    assert option["enum"] == ["strict", "fewest-non-alternating"]
    assert option["default"] == "strict"
    assert "422" in option["description"] and "/info" in option["description"]
    info = schemas["CompositionInfo"]["properties"]
    for field in ("non_alternating", "non_alternating_sites", "non_alternating_minimal"):
        assert info[field]["description"], field
