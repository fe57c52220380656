"""``GET /gallery``: the gallery as a server-rendered HTML page (issue 5).

A grid of thumbnail cards from :func:`service.jobs.gallery.gallery_query` — fitness,
generation and operator on each, linked to the full-size phenotype — with a
filters form (kind, job, sort) and keyset paging (a "next" cursor and a "first
page" link). For a job, a small inline script reads ``GET /v1/jobs/{id}``; when
the job awaits the designer's choice, the cards of its current population get a
checkbox and the page a "Breed next generation" button that posts the picked
ids to ``POST /v1/jobs/{id}/choice``, shows the problem's ``detail`` when it is
refused, and opens the next generation once the job has bred and scored it.

Everything a client supplies is escaped (Jinja2 autoescaping). The page loads
nothing from elsewhere; its Content-Security-Policy allows images, fetches and
forms to this origin only, and the inline style and script by a fresh nonce.
Bad query parameters (a cursor the gallery did not hand out among them) answer
a 422 page naming the field — or the problem document to a client that asks for
JSON — never a 500. An unknown job is an empty gallery; the script says the job
cannot be read.
"""

from __future__ import annotations

import secrets
from typing import Any, Literal
from urllib.parse import urlencode
from uuid import UUID

from fastapi import APIRouter, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse
from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from schemas.api import MAX_PAGE_SIZE
from schemas.evolution import MAX_GENERATIONS
from service.api.problems import (
    field_problem,
    problem_detail,
    problem_response,
    validation_problems,
)
from service.jobs.gallery import gallery_query
from service.kinds import KINDS
from service.storage.store import InvalidCursor

__all__ = ["GalleryQuery", "gallery_page_router"]

#: Cards on a page unless ``limit`` says otherwise (fills rows of 2, 3, 4 and 6).
DEFAULT_LIMIT = 24

_env = Environment(
    loader=PackageLoader("service.api", "templates"),
    autoescape=select_autoescape(["html"]),
    undefined=StrictUndefined,
    trim_blocks=True,
    lstrip_blocks=True,
)
_env.filters["fitness"] = lambda v: "—" if v is None else f"{float(v):.3f}"
_env.filters["day"] = lambda v: str(v)[:10]


class GalleryQuery(BaseModel):
    """The page's query parameters; an empty value (a blank form field) is no value."""

    model_config = ConfigDict(extra="ignore", frozen=True)

    kind: Literal[tuple(KINDS)] | None = None  # type: ignore[valid-type]
    job: UUID | None = None
    generation: int | None = Field(None, ge=0, le=MAX_GENERATIONS)
    current: bool | None = Field(None, description="with job: only its current population")
    sort: Literal["fitness", "created"] | None = None
    cursor: str | None = Field(None, min_length=1, max_length=512)
    limit: int = Field(DEFAULT_LIMIT, ge=1, le=MAX_PAGE_SIZE)

    @property
    def order(self) -> str:
        """The sort in effect: as asked, else by fitness within a job, newest first outside."""
        return self.sort or ("fitness" if self.job else "created")

    def url(self, **changes: Any) -> str:
        """``/gallery`` with these parameters, ``changes`` applied (``None`` drops one)."""
        params = {k: v for k, v in self.model_dump(mode="json").items() if v is not None}
        if params.get("limit") == DEFAULT_LIMIT:
            del params["limit"]
        for key, value in changes.items():
            if value is None:
                params.pop(key, None)
            else:
                params[key] = value
        return "/gallery" + (f"?{urlencode(params)}" if params else "")


def _local(url: Any) -> str | None:
    """``url`` if it is a path on this origin, else None (never a script or elsewhere)."""
    if isinstance(url, str) and url.startswith("/") and not url.startswith("//"):
        return url
    return None


def _card(item: dict[str, Any]) -> dict[str, Any]:
    kind = KINDS.get(item.get("kind", ""))
    return {
        **item,
        "title": kind.title if kind else item.get("kind", ""),
        "thumbnail_url": _local(item.get("thumbnail_url")),
        "thumbnail_2x_url": _local(item.get("thumbnail_2x_url")),
        "render_url": _local(item.get("render_url")),
        "scores": item.get("scores") or {},
    }


def _query(store: Any, q: GalleryQuery) -> dict[str, Any]:
    return gallery_query(store, kind=q.kind, job=str(q.job) if q.job else None,
                         generation=q.generation, current=bool(q.current),
                         sort="fitness" if q.order == "fitness" else "created",
                         limit=q.limit, cursor=q.cursor)


def _headers(nonce: str) -> dict[str, str]:
    csp = (
        "default-src 'none'; img-src 'self'; connect-src 'self'; form-action 'self'; "
        f"style-src 'nonce-{nonce}'; script-src 'nonce-{nonce}'; "
        "base-uri 'none'; frame-ancestors 'none'"
    )
    return {
        "Content-Security-Policy": csp,
        "X-Content-Type-Options": "nosniff",
        "Referrer-Policy": "same-origin",
        "Cache-Control": "no-cache",
    }


def _page(template: str, code: int, **context: Any) -> HTMLResponse:
    nonce = secrets.token_urlsafe(18)
    body = _env.get_template(template).render(
        nonce=nonce, kinds=list(KINDS.values()), default_limit=DEFAULT_LIMIT, **context)
    return HTMLResponse(body, status_code=code, headers=_headers(nonce))


def _wants_json(request: Request) -> bool:
    """Whether the client asked for JSON and not for HTML (an API client, not a browser)."""
    accept = request.headers.get("accept", "")
    return "json" in accept and "text/html" not in accept


def _error(request: Request, status: int, heading: str, problems: list[dict[str, Any]],
           q: GalleryQuery | None, raw: dict[str, str]) -> Response:
    """The error page, or for a client asking for JSON the problem document."""
    if _wants_json(request):
        return problem_response(status, problem_detail(problems), slug="validation",
                                errors=problems)
    return _page("gallery_error.html", status, status=status, heading=heading,
                 problems=problems, q=q or GalleryQuery(), raw=raw)


def gallery_page_router() -> APIRouter:
    """``GET /gallery``: the HTML page (left out of the OpenAPI document, which is JSON's)."""
    router = APIRouter(tags=["gallery"])

    @router.get("/gallery", response_class=HTMLResponse, include_in_schema=False)
    async def gallery(request: Request) -> Response:
        raw = {k: v for k, v in request.query_params.items() if v.strip()}
        try:
            q = GalleryQuery.model_validate(raw)
        except ValidationError as exc:
            return _error(request, 422, "These filters cannot be read",
                          validation_problems(exc.errors(include_input=False), ("query",)),
                          None, raw)
        try:
            page = await run_in_threadpool(_query, request.app.state.store, q)
        except InvalidCursor as exc:
            return _error(request, 422, "This page of the gallery cannot be found",
                          [field_problem("cursor", str(exc), where="query")], q, raw)
        cards = [_card(item) for item in page.get("data", [])]
        nxt = page.get("next")
        return _page("gallery.html", 200, q=q, raw=raw, cards=cards,
                     next_url=q.url(cursor=nxt) if nxt else None,
                     first_url=q.url(cursor=None) if q.cursor else None)

    icon = _env.loader.get_source(_env, "gallery_icon.svg")[0].encode()  # type: ignore[union-attr]

    @router.get("/gallery/icon.svg", include_in_schema=False)
    async def gallery_icon() -> Response:
        return Response(icon, media_type="image/svg+xml",
                        headers={"Cache-Control": "public, max-age=86400"})

    return router
