"""``GET /gallery`` in a real headless Chromium, and its HTML over plain HTTP.

One ``celtic serve`` for the module (serial job map, two render workers) holds
one small interactive job: population 4, 2 generations, 3 × 3 grids, started
from designs stored through the API. Chromium is Debian's (``/usr/bin/chromium``),
driven by Playwright without ``playwright install``: when it is missing the
fixture installs it once with apt-get (as root), else the browser tests skip.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from typing import Any

import httpx
import pytest

from tests.service.browser_support import launched_chromium
from tests.service.conftest import Server
from tests.service.jobs_support import client_of, serving, wait_for

#: The job's name reaches every individual's name: HTML the page must escape.
HOSTILE = '<script>alert("x")</script> & <b>co</b>'
JOB_SPEC = {
    "kind": "designs", "population": 4, "generations": 2, "seed": 5, "interactive": True,
    "name": HOSTILE, "init": {"grid": {"width": 3, "height": 3}},
    "fitness": {"grid_fit": 1.0, "single_cord": 1.0},
}


# ---- the server and its data ----------------------------------------------------------


@pytest.fixture(scope="module")
def srv(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    with serving(tmp_path_factory.mktemp("gallery-page"), CELTIC_JOB_PROCESSES="1",
                 CELTIC_RENDER_WORKERS="2") as server:
        yield server


@pytest.fixture(scope="module")
def http(srv: Server) -> Iterator[httpx.Client]:
    with client_of(srv) as c:
        yield c


@pytest.fixture(scope="module")
def job(http: httpx.Client) -> dict:
    """An interactive job awaiting its first choice, begun from two stored designs."""
    initial = []
    for i, (w, h) in enumerate([(3, 3), (3, 3)]):
        r = http.post("/v1/designs", json={"name": f"seed {i} {HOSTILE}", "tags": [],
                                           "genotype": {"grid": {"width": w, "height": h}}})
        assert r.status_code == 201, r.text
        initial.append(r.json()["id"])
    r = http.post("/v1/jobs", json={**JOB_SPEC, "initial": initial})
    if r.status_code in (404, 405):
        pytest.skip("evolution jobs are not in the service yet (POST /v1/jobs is missing)")
    assert r.status_code == 202, r.text
    return wait_for(http, r.json()["id"], lambda j: j["awaiting_choice"])


# ---- plain HTTP -----------------------------------------------------------------------


@pytest.mark.slow
def test_the_page_escapes_what_clients_named(http: httpx.Client, job: dict) -> None:
    r = http.get("/gallery", params={"job": job["id"]})
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    body = r.text
    assert HOSTILE not in body and "<b>co</b>" not in body
    assert "&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt; &amp; &lt;b&gt;co&lt;/b&gt;" in body
    assert body.count("<script") == 1  # the page's own, nothing a name smuggled in
    assert body.count('class="card"') == 4
    for item in http.get("/v1/gallery", params={"job": job["id"]}).json()["data"]:
        assert f'src="{item["thumbnail_url"]}"' in body
        assert f'href="{item["render_url"]}"' in body
        assert f"<strong>{item['fitness']:.3f}</strong>" in body


def test_the_page_has_a_strict_content_security_policy(http: httpx.Client, job: dict) -> None:
    r = http.get("/gallery", params={"job": job["id"]})
    csp = dict(d.strip().split(" ", 1) for d in r.headers["content-security-policy"].split(";"))
    assert csp["default-src"] == "'none'"
    assert csp["img-src"] == csp["connect-src"] == csp["form-action"] == "'self'"
    nonce = re.fullmatch(r"'nonce-([A-Za-z0-9_-]{16,})'", csp["script-src"]).group(1)
    assert csp["style-src"] == f"'nonce-{nonce}'"
    assert "unsafe" not in r.headers["content-security-policy"]
    assert f'<script nonce="{nonce}">' in r.text and f'<style nonce="{nonce}">' in r.text
    assert r.headers["x-content-type-options"] == "nosniff"
    # Nothing from elsewhere: every src, href and action is a path on this origin.
    for url in re.findall(r'(?:src|href|action)="([^"]*)"', r.text):
        assert url.startswith("/") and not url.startswith("//"), url
    again = http.get("/gallery").headers["content-security-policy"]
    assert f"nonce-{nonce}" not in again  # a fresh nonce each time


@pytest.mark.parametrize("query, status, field", [
    ("limit=0", 422, "limit"),
    ("limit=101", 422, "limit"),
    ("limit=ten", 422, "limit"),
    ("sort=beauty", 422, "sort"),
    ("kind=cats", 422, "kind"),
    ("job=not-a-uuid", 422, "job"),
    ("generation=-1", 422, "generation"),
    ("generation=1e9", 422, "generation"),
    ("cursor=%00%ff", 422, "cursor"),
    ("cursor=" + "x" * 600, 422, "cursor"),
    ("kind=%3Cscript%3E&limit=%3Cb%3E", 422, "kind"),
])
def test_bad_parameters_answer_a_4xx_page_naming_them(
    http: httpx.Client, query: str, status: int, field: str
) -> None:
    r = http.get(f"/gallery?{query}")
    assert r.status_code == status and r.headers["content-type"].startswith("text/html")
    assert f"<strong>{field}</strong>" in r.text
    assert "<script>" not in r.text.lower() and "<b>" not in r.text
    assert "content-security-policy" in r.headers
    problem = http.get(f"/gallery?{query}", headers={"Accept": "application/json"})
    assert problem.status_code == status
    assert problem.headers["content-type"] == "application/problem+json"
    assert problem.json()["errors"][0]["field"] == field
    assert problem.json()["errors"][0]["in"] == "query"


def test_blank_form_fields_mean_no_filter(http: httpx.Client) -> None:
    r = http.get("/gallery?kind=&job=&generation=&sort=&cursor=")
    assert r.status_code == 200


# ---- the browser ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with launched_chromium() as b:
        yield b


class Tab:
    """A page that records console errors and uncaught exceptions."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.errors: list[str] = []
        page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: self.errors.append(f"uncaught: {e}"))
        # Generous: thumbnails are rendered on demand by a server that shares a busy
        # machine with the rest of the suite; each wait ends as soon as the page is ready.
        page.set_default_timeout(120_000)

    def thumbnails(self) -> list[int]:
        """The naturalWidth of every thumbnail, once they have all loaded (or failed)."""
        self.page.wait_for_function(
            "() => [...document.images].every(i => i.complete)", timeout=120_000)
        return self.page.eval_on_selector_all(".card img", "els => els.map(i => i.naturalWidth)")


@pytest.fixture
def tab(browser: Any) -> Iterator[Tab]:
    context = browser.new_context(viewport={"width": 1280, "height": 1600})
    try:
        yield Tab(context.new_page())
    finally:
        context.close()


def test_the_page_shows_the_thumbnails(srv: Server, job: dict, tab: Tab) -> None:
    response = tab.page.goto(f"{srv.url}/gallery?job={job['id']}")
    assert response is not None and response.status == 200
    assert tab.page.title() == "Gallery · Celtic Canvas"
    widths = tab.thumbnails()
    assert widths == [256] * 4  # the PNGs arrived and decoded
    status = tab.page.locator("#job-status")
    assert "awaiting your choice" in status.inner_text()
    assert HOSTILE in status.inner_text()  # the script put the name in as text, not HTML
    assert tab.page.locator(".pick input:visible").count() == 4
    assert tab.errors == []


def test_paging_follows_the_cursor_and_returns_to_the_first_page(
    srv: Server, job: dict, tab: Tab
) -> None:
    page = tab.page
    page.goto(f"{srv.url}/gallery?job={job['id']}&limit=3")
    first = page.eval_on_selector_all(".card", "els => els.map(e => e.dataset.id)")
    assert len(first) == 3 and tab.thumbnails() == [256] * 3
    page.click("a[rel=next]")
    page.wait_for_url(re.compile(r"cursor="))
    second = page.eval_on_selector_all(".card", "els => els.map(e => e.dataset.id)")
    assert len(second) == 1 and not set(first) & set(second)
    assert set(first) | set(second) == set(job["population"])
    assert page.locator("a[rel=next]").count() == 0 and tab.thumbnails() == [256]
    page.click("a[rel=first]")
    page.wait_for_url(re.compile(r"^(?!.*cursor=)"))
    assert page.eval_on_selector_all(".card", "els => els.map(e => e.dataset.id)") == first
    assert tab.errors == []


def test_a_refused_choice_shows_the_problem(srv: Server, job: dict, tab: Tab) -> None:
    page = tab.page
    detail = "parents: pick two parents or more"
    page.route(f"**/v1/jobs/{job['id']}/choice", lambda route: route.fulfill(
        status=422, content_type="application/problem+json",
        body=json.dumps({"type": "/problems/validation", "title": "Unprocessable Content",
                         "status": 422, "detail": detail})))
    page.goto(f"{srv.url}/gallery?job={job['id']}")
    assert page.locator("#breed").is_disabled()
    page.locator(".pick input").first.check()
    assert "1 parent picked" in page.locator("#picked").inner_text()
    page.click("#breed")
    alert = page.locator("#alert")
    alert.wait_for(state="visible")
    assert alert.inner_text() == detail
    assert page.locator("#breed").is_enabled()  # the designer can try again
    assert all("422" in e for e in tab.errors), tab.errors  # only the refusal itself


def test_breeding_from_two_picks_opens_the_next_generation(
    srv: Server, http: httpx.Client, job: dict, tab: Tab
) -> None:
    page = tab.page
    page.goto(f"{srv.url}/gallery?job={job['id']}&generation=0")
    boxes = page.locator(".pick input:visible")
    boxes.first.wait_for()
    picked = [boxes.nth(i).get_attribute("value") for i in (0, 1)]
    boxes.nth(0).check()
    boxes.nth(1).check()
    assert "2 parents picked" in page.locator("#picked").inner_text()
    page.click("#breed")
    page.wait_for_url(re.compile(r"generation=1"), timeout=180_000)
    after = http.get(f"/v1/jobs/{job['id']}").json()
    assert after["progress"]["generation"] == 1
    cards = page.eval_on_selector_all(".card", "els => els.map(e => e.dataset.id)")
    assert cards and tab.thumbnails() == [256] * len(cards)
    items = http.get("/v1/gallery", params={"job": job["id"], "generation": 1}).json()["data"]
    assert {i["id"] for i in items} == set(cards)
    assert any(set(i["parents"]) & set(picked) for i in items)  # bred from the picks
    assert tab.errors == []
