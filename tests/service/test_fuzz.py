"""Schemathesis against the service's own OpenAPI document, over real HTTP.

Bounded: ``max_examples`` per operation. Every answer must match the schema
and none may be a server error — except that a render (or a composition's
check, which solves every element's crossings together) may honestly run out
of time (504) or of render slots (503): grids up to 200 × 200 are valid and the
largest take minutes, so the fuzz server gets a one-second render limit.
"""

from __future__ import annotations

import os
import zlib
from collections.abc import Iterator

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import response_schema_conformance

from service.app import create_app
from service.settings import Settings
from tests.service.conftest import Server, create

MAX_EXAMPLES = 25
RENDER_LIMITS = {"/problems/render-timeout", "/problems/render-busy"}


@pytest.fixture(scope="module")
def fuzz_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    workdir = tmp_path_factory.mktemp("fuzz")
    srv = Server(workdir, workdir / "fuzz.db", env={"CELTIC_RENDER_TIMEOUT_S": "1"}).start()
    try:
        yield srv
    finally:
        srv.stop()
    out = srv.output()
    assert "Traceback" not in out and "database is locked" not in out, out[-3000:]


@pytest.fixture(scope="module")
def seeded_id(fuzz_server: Server) -> str:
    """A stored design, so that the {id} operations reach more than their 404."""
    with httpx.Client(base_url=fuzz_server.url) as c:
        return create(c, "seed", ["fuzz"]).json()["id"]


# The document is the app's own, built in-process (no database needed for that) with
# the fuzz server's settings; the requests go to the live server. (Loading it from the
# live URL through a fixture, schemathesis.pytest.from_fixture, trips over pytest 9.)
schema = schemathesis.openapi.from_dict(create_app(Settings(render_timeout_s=1)).openapi())


# Derandomized so that CI sees the same requests on every run (a failure there can
# be reproduced); CELTIC_FUZZ_RANDOM=1 explores new ones.
@schema.parametrize()
@settings(max_examples=MAX_EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck),
          derandomize=os.environ.get("CELTIC_FUZZ_RANDOM") != "1")
def test_api_conforms_and_never_fails(
    case: schemathesis.Case, fuzz_server: Server, seeded_id: str
) -> None:
    # Half the cases (chosen by a hash, so runs repeat) aim at the stored design, and
    # half the updates carry If-Match: * so that they get past the precondition.
    params = case.path_parameters or {}
    if "id" in params and case.method != "DELETE" and zlib.crc32(str(params["id"]).encode()) % 2:
        params["id"] = seeded_id
        if case.method in ("PUT", "PATCH"):
            case.headers = {**(case.headers or {}), "If-Match": "*"}
    response = case.call(base_url=fuzz_server.url, timeout=30)
    checks = [response_schema_conformance]
    # Renders, and the checks and summaries of compositions (which solve every
    # element's crossings together), are bounded by the time limit, not by size alone.
    # So are the checks of guide curves: a lattice walk of 4096 steps takes about the
    # fuzz server's one second to build on a loaded machine.
    bounded = case.operation.path.endswith((".svg", ".png", "/render", "/info")) or (
        case.operation.path.startswith(("/v1/compositions", "/v1/guide-curves"))
        and case.method in ("POST", "PUT", "PATCH")
    )
    limited = (
        response.status_code in (503, 504)
        and bounded
        and response.json().get("type") in RENDER_LIMITS
    )
    if not limited:
        checks.append(not_a_server_error)
    case.validate_response(response, checks=checks)
