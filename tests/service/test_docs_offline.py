"""``/docs`` and ``/redoc`` work without the internet: every script, style and icon
they load comes from this server."""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any
from urllib.parse import urlsplit

import httpx
import pytest

from tests.service.browser_support import launched_chromium
from tests.service.conftest import Server

#: What each kind of asset must be served as.
MEDIA = {".js": "javascript", ".css": "text/css", ".png": "image/png"}


def _references(html: str) -> list[str]:
    return re.findall(r'(?:src|href)="([^"]*)"', html) + re.findall(
        r"""url:\s*'([^']*)'""", html) + re.findall(r'spec-url="([^"]*)"', html)


@pytest.mark.parametrize(("page", "script"), [
    ("/docs", "SwaggerUIBundle"), ("/redoc", "Redoc")])
def test_the_pages_load_only_from_this_origin(client: httpx.Client, page: str,
                                              script: str) -> None:
    r = client.get(page)
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    urls = _references(r.text)
    assert any(u.endswith(".js") for u in urls), urls
    assert "/openapi.json" in urls
    for url in urls:
        assert url.startswith("/") and not url.startswith("//"), url  # same origin
        asset = client.get(url)
        assert asset.status_code == 200, url
        kind = next((MEDIA[ext] for ext in MEDIA if urlsplit(url).path.endswith(ext)), "json")
        assert kind in asset.headers["content-type"], (url, asset.headers["content-type"])
        if url.endswith(".js"):
            assert script in asset.text and len(asset.content) > 100_000  # the real bundle
            assert "max-age" in asset.headers["cache-control"]
    assert "cdn." not in r.text and "fonts.googleapis" not in r.text
    # ... and the browser is told to stay here (ReDoc's bundle names a CDN logo).
    csp = r.headers["content-security-policy"]
    assert "default-src 'self'" in csp and "http" not in csp


def test_an_unknown_asset_is_a_404_problem(client: httpx.Client) -> None:
    js = next(u for u in _references(client.get("/docs").text) if u.endswith(".js"))
    r = client.get(js.rsplit("/", 1)[0] + "/nothing.js")
    assert r.status_code == 404 and r.headers["content-type"] == "application/problem+json"


# ---- the browser, with every other origin blocked ----------------------------------------


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with launched_chromium() as b:
        yield b


@pytest.fixture
def offline_page(browser: Any, server: Server) -> Iterator[tuple[Any, list[str], list[str]]]:
    """A page that may reach the server only: any other request is refused and noted."""
    context = browser.new_context(viewport={"width": 1280, "height": 1600})
    elsewhere: list[str] = []
    errors: list[str] = []

    def only_here(route: Any) -> None:
        if route.request.url.startswith(server.url + "/"):
            route.continue_()
        else:
            elsewhere.append(route.request.url)
            route.abort()

    context.route("**/*", only_here)
    page = context.new_page()
    page.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))
    page.set_default_timeout(30_000)
    try:
        yield page, elsewhere, errors
    finally:
        context.close()


def test_swagger_ui_renders_the_operations_offline(
    offline_page: tuple[Any, list[str], list[str]], server: Server
) -> None:
    page, elsewhere, errors = offline_page
    page.goto(f"{server.url}/docs")
    page.wait_for_selector(".opblock")
    assert page.locator(".opblock").count() >= 30
    assert page.locator(".opblock-summary-path", has_text="/v1/designs/{id}").count() >= 1
    assert elsewhere == [] and errors == []


def test_redoc_renders_the_operations_offline(
    offline_page: tuple[Any, list[str], list[str]], server: Server
) -> None:
    page, elsewhere, errors = offline_page
    page.goto(f"{server.url}/redoc")
    page.wait_for_selector("[data-section-id^='operation/']")
    assert page.locator("[data-section-id^='operation/']").count() >= 30
    assert elsewhere == [] and errors == []
