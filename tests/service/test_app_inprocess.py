"""In-process checks of the pieces: settings, merge patch, time limits, the catch-all."""

from __future__ import annotations

import json
from pathlib import Path

import anyio
import httpx
import pytest

from service.api.resources import merge_patch
from service.app import create_app
from service.cli.main import _parser
from service.settings import Settings
from service.storage.store import InvalidCursor, decode_cursor, encode_cursor


def test_settings_from_environment_and_defaults(monkeypatch: pytest.MonkeyPatch,
                                                tmp_path: Path) -> None:
    s = Settings(data_dir=tmp_path)
    assert s.database_url == f"sqlite:///{tmp_path.resolve()}/celtic.db"
    assert (s.render_timeout_s, s.max_body_bytes, s.max_render_px, s.thumbnail_px) == (
        10, 2**20, 4096, 256)
    monkeypatch.setenv("CELTIC_DATABASE_URL", "sqlite:////x/y.db")
    monkeypatch.setenv("CELTIC_MAX_BODY_BYTES", "1234")
    s = Settings()
    assert s.database_url == "sqlite:////x/y.db" and s.max_body_bytes == 1234


def test_serve_options() -> None:
    args = _parser().parse_args(["serve", "--port", "9", "--db", "x.db"])
    assert (args.host, args.port, args.db) == ("127.0.0.1", 9, "x.db")


@pytest.mark.parametrize(
    ("target", "patch", "result"),  # RFC 7396, appendix A
    [
        ({"a": "b"}, {"a": "c"}, {"a": "c"}),
        ({"a": "b"}, {"b": "c"}, {"a": "b", "b": "c"}),
        ({"a": "b"}, {"a": None}, {}),
        ({"a": "b", "b": "c"}, {"a": None}, {"b": "c"}),
        ({"a": ["b"]}, {"a": "c"}, {"a": "c"}),
        ({"a": {"b": "c"}}, {"a": {"b": "d", "c": None}}, {"a": {"b": "d"}}),
        ({"a": [{"b": "c"}]}, {"a": [1]}, {"a": [1]}),
        ({}, {"a": {"bb": {"ccc": None}}}, {"a": {"bb": {"ccc": None}}}),
    ],
)
def test_merge_patch(target: dict, patch: dict, result: dict) -> None:
    assert merge_patch(target, patch) == result


def test_cursor_round_trip_and_refusal() -> None:
    from datetime import datetime

    at = datetime(2025, 1, 2, 3, 4, 5, 678901)
    id_ = "00000000-0000-4000-8000-000000000001"
    assert decode_cursor(encode_cursor(at, id_)) == (at, id_)
    for bad in ("", "!!!", "bnVsbA", encode_cursor(at, id_)[:-3]):
        with pytest.raises(InvalidCursor):
            decode_cursor(bad)


async def _call(settings: Settings, method: str, url: str, **kw) -> httpx.Response:
    # One worker, no spare: the pool's own tests cover more (tests/service/test_worker_pool.py).
    app = create_app(settings.model_copy(update={"render_workers": 1, "worker_spares": 0}))

    async def boom() -> None:
        raise RuntimeError("a genuine bug")

    app.add_api_route("/boom", boom)
    async with app.router.lifespan_context(app):
        transport = httpx.ASGITransport(app=app, raise_app_exceptions=False)
        async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
            return await c.request(method, url, **kw)


def test_a_render_past_its_time_limit_is_a_504_problem(tmp_path: Path) -> None:
    settings = Settings(data_dir=tmp_path, render_timeout_s=0.05, render_workers=1,
                        worker_spares=0)
    # 60 × 60 takes seconds on any machine (12 × 12, ~0.2 s here, was within 4× of the
    # limit): the render must outlast the limit however fast the machine.
    body = {"kind": "designs", "genotype": {"grid": {"width": 60, "height": 60}}}
    r = anyio.run(lambda: _call(settings, "POST", "/v1/render", json=body))
    assert r.status_code == 504 and r.headers["content-type"] == "application/problem+json"
    assert r.json()["type"] == "/problems/render-timeout"


def test_a_bug_is_a_logged_500_problem(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    r = anyio.run(lambda: _call(Settings(data_dir=tmp_path), "GET", "/boom"))
    assert r.status_code == 500 and r.json()["type"] == "/problems/internal"
    assert "a genuine bug" not in r.text
    assert any("unhandled error" in rec.message for rec in caplog.records)


def test_a_workers_validation_errors_point_into_the_genotype() -> None:
    # The worker validates the genotype on its own; the problem it answers points at
    # the errors from the request document.
    from service.rendering.pool import WorkerPool, WorkRefused

    bad = {"grid": {"width": 0, "height": 2}, "style": {"cord_width": 0.42, "gap": 0.1},
           "a/b": 1}

    async def render() -> dict:
        async with WorkerPool(workers=1, spares=0) as pool:
            with pytest.raises(WorkRefused) as info:
                await pool.run("render", {"kind": "designs", "genotype": json.dumps(bad),
                                          "format": "svg", "size": None})
            return info.value.problem

    problem = anyio.run(render)
    assert problem["status"] == 422
    errors = {e["field"]: e for e in problem["errors"]}
    assert set(errors) == {"/genotype/grid/width", "/genotype/style", "/genotype/a~1b"}
    assert errors["/genotype/grid/width"]["limit"] == 1
    assert errors["/genotype/style"]["message"].startswith("cord_width")
    assert problem["detail"].startswith("/genotype/grid/width: ")
    assert "Value error" not in json.dumps(problem)


def test_documents_stored_before_a_rule_tightened_stay_readable(tmp_path: Path) -> None:
    # A style stored before the rule for cords beside breaks (evolution made such
    # styles: cord 0.38, gap 0.1) must still list and load: it answered an error when
    # the response re-validated it. Its renders refuse it with a 422 naming the rule.
    old = {"grid": {"width": 3, "height": 3}, "style": {"cord_width": 0.38, "gap": 0.1}}
    settings = Settings(data_dir=tmp_path, render_workers=1, worker_spares=0)

    async def scenario() -> list[httpx.Response]:
        app = create_app(settings)
        async with app.router.lifespan_context(app):
            doc = app.state.store.create("designs", "old", ["evolved"], old)
            transport = httpx.ASGITransport(app=app, raise_app_exceptions=False)
            async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
                return [await c.get(f"/v1/designs/{doc.id}"), await c.get("/v1/designs"),
                        await c.get(f"/v1/designs/{doc.id}/render.svg")]

    one, page, render = anyio.run(scenario)
    assert one.status_code == 200 and one.json()["genotype"]["style"]["gap"] == 0.1
    assert page.status_code == 200 and page.json()["data"][0]["genotype"] == one.json()["genotype"]
    assert render.status_code == 422
    assert "beside a break" in render.json()["errors"][0]["message"]
