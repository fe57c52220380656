"""The HTTP resources: one router factory for every stored kind, and ``POST /v1/render``.

``resource_router(kind, settings)`` builds ``/v1/<kind>`` — create, list, get,
replace, patch, delete, info and the renders — from the kind's models and
engine calls; nothing here knows what a design is.

Concurrency control: a document's ETag is ``"<version>"``. ``PUT`` and
``PATCH`` need ``If-Match`` (428 without it, 412 when stale), and the version
is checked again inside the ``UPDATE`` so a race between two matching requests
still lets only one through.

No ``from __future__ import annotations`` here: the endpoints are closures over
the kind's models and FastAPI must see those classes, not strings.
"""

from typing import Annotated, Any, Protocol, Union, cast
from uuid import UUID

from fastapi import APIRouter, Depends, Header, Query, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field, ValidationError

from schemas.api import MAX_NAME_LENGTH, MAX_PAGE_SIZE, MAX_TAG_LENGTH, MAX_TAGS, Tag
from schemas.canonical import canonical_document
from schemas.style import STORED
from service.api.dependencies import StoreDep, WorkersDep, problems, require_json
from service.api.problems import ProblemException, field_problem, invalid, validation_problems
from service.kinds import Kind
from service.rendering.pool import WorkerPool
from service.rendering.render import Format, render_bytes
from service.settings import MIN_RENDER_PX, Settings
from service.storage.store import Document, NotFound, Store, VersionMismatch

__all__ = ["merge_patch", "render_router", "resource_router"]

class _Body(Protocol):
    """What every kind's create payload holds (its model is made per kind at run time,
    so the type checker sees it through this)."""

    name: str
    tags: list[str]
    genotype: BaseModel


#: Renders of a stored document may change when it does; revalidate after a minute.
ID_CACHE = "public, max-age=60"
#: Renders addressed by their content never change.
HASH_CACHE = "public, max-age=31536000, immutable"



#: The OpenAPI schema of each picture format: PNG bytes, SVG text.
IMAGE_SCHEMAS = {
    "image/png": {"type": "string", "format": "binary"},
    "image/svg+xml": {"type": "string", "description": "an SVG document"},
}


def _image(what: str, *media_types: str) -> dict[int | str, dict[str, Any]]:
    """The OpenAPI ``200`` of an answer that is a picture in one of ``media_types``."""
    return {200: {"description": what,
                  "content": {m: {"schema": IMAGE_SCHEMAS[m]} for m in media_types}}}


async def prepared(kind: Kind, genotype: BaseModel, store: Store) -> BaseModel:
    """The genotype with its references to stored documents resolved (``kind.prepare``).

    A reference to a missing document is a 422 naming the field (a JSON pointer).
    """
    if kind.prepare is None:
        return genotype

    def lookup(other: str, id_: str, field: str) -> dict[str, Any]:
        try:
            return store.get(other, id_).genotype
        except NotFound:
            raise invalid([field_problem(field, f"no stored {other} with id {id_}")]) from None

    return await run_in_threadpool(kind.prepare, genotype, lookup)


def _tags_in(header: str | None) -> list[str]:
    return [t.strip() for t in (header or "").split(",") if t.strip()]


def _none_match(header: str | None, etag: str) -> bool:
    """Whether If-None-Match matches ``etag`` (weak comparison, RFC 9110 §13.1.2)."""
    tags = _tags_in(header)
    return "*" in tags or any(t.removeprefix("W/") == etag for t in tags)


def _if_match_versions(header: str | None) -> set[int] | None:
    """The versions If-Match accepts; ``None`` for ``*``. Raises 428 when absent."""
    tags = _tags_in(header)
    if not tags:
        raise ProblemException(
            428, "this request needs If-Match with the ETag of the version it replaces",
            slug="precondition-required",
            errors=[field_problem("If-Match", "missing", where="header")],
        )
    if "*" in tags:
        return None
    versions = set()
    for t in tags:  # strong comparison: weak tags never match
        if t.startswith('"') and t.endswith('"') and t[1:-1].isdigit() and len(t) < 20:
            versions.add(int(t[1:-1]))
    return versions


def _expected(versions: set[int] | None, current: Document) -> int | None:
    if versions is not None and current.version not in versions:
        raise VersionMismatch(current.version)
    return None if versions is None else current.version


IfMatch = Annotated[
    str | None,
    Header(description="the ETag this request replaces; required for PUT and PATCH"),
]
IfNoneMatch = Annotated[str | None, Header(description="answer 304 if the ETag is current")]


def merge_patch(target: Any, patch: Any) -> Any:
    """RFC 7396 JSON merge patch of ``target`` by ``patch``.

    Recursion follows ``target``, whose depth the schemas bound, not the patch.
    """
    if not isinstance(patch, dict):
        return patch
    out = dict(target) if isinstance(target, dict) else {}
    for key, value in patch.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(out.get(key), dict):
            out[key] = merge_patch(out[key], value)
        else:
            out[key] = value
    return out


def _image_response(
    request: Request, data: bytes, etag: str, media_type: str, cache: str
) -> Response:
    headers = {"ETag": etag, "Cache-Control": cache}
    if _none_match(request.headers.get("if-none-match"), etag):
        return Response(status_code=304, headers=headers)
    return Response(data, media_type=media_type, headers=headers)


def resource_router(kind: Kind, settings: Settings) -> APIRouter:
    """``/v1/<kind.name>``: the document endpoints and renders of one kind."""
    router = APIRouter(prefix=f"/v1/{kind.name}", tags=[kind.name])
    Create, Patch, Public, Page = kind.create, kind.patch, kind.public, kind.page
    title = kind.title
    max_px = settings.max_render_px
    json_only = [Depends(require_json)]

    def public(doc: Document) -> dict[str, Any]:
        # As stored: a document stored before a rule of the schema tightened (a style's
        # cross-field rule) still lists and loads; its renders and /info refuse it with
        # a 422 naming the rule (stored_genotype validates without this context).
        return Public.model_validate(doc.__dict__, context=STORED).model_dump(mode="json")

    def doc_response(doc: Document, status: int = 200, **headers: str) -> JSONResponse:
        return JSONResponse(public(doc), status_code=status,
                            headers={"ETag": doc.etag, **headers})

    async def checked(body: _Body, store: Store, workers: WorkerPool) -> dict[str, Any]:
        """The validated genotype as JSON, once the engine (in a worker) agrees it can be
        built."""
        resolved = await prepared(kind, body.genotype, store)
        await workers.run("check", {"kind": kind.name, "genotype": canonical_document(resolved)})
        genotype: dict[str, Any] = body.genotype.model_dump(mode="json")
        return genotype

    async def load(store: Store, id_: UUID) -> Document:
        return await run_in_threadpool(store.get, kind.name, str(id_))

    def stored_genotype(doc: Document) -> BaseModel:
        """A stored document's genotype as its model; should the schema have changed
        since it was stored, a 422 pointing into the document."""
        try:
            return kind.schema.model_validate(doc.genotype)
        except ValidationError as exc:
            raise invalid(validation_problems(exc.errors(include_input=False), ("genotype",),
                                              {"genotype": doc.genotype})) from None

    @router.post(
        "", status_code=201, response_model=Public, dependencies=json_only,
        summary=f"Store a {title}",
        description=f"Store a new {title}. Body at most {settings.max_body_bytes} bytes; "
        f"name 1–{MAX_NAME_LENGTH} characters, at most {MAX_TAGS} tags of 1–{MAX_TAG_LENGTH} "
        f"characters, grid at most {settings.max_grid_size} × {settings.max_grid_size} "
        "(CELTIC_MAX_GRID_SIZE), unknown fields refused. "
        "Answers 201 with Location and ETag.",
        responses=problems(400, 413, 415, 422, 503, 504),
    )
    async def create(
        body: Create, store: StoreDep, workers: WorkersDep  # type: ignore[valid-type]
    ) -> JSONResponse:
        new = cast(_Body, body)
        genotype = await checked(new, store, workers)
        doc = await run_in_threadpool(store.create, kind.name, new.name, new.tags, genotype)
        return doc_response(doc, 201, Location=f"/v1/{kind.name}/{doc.id}")

    @router.get(
        "", response_model=Page, summary=f"List {kind.name}",
        description=f"Newest first. `limit` 1–{MAX_PAGE_SIZE}; pass `next` back as `cursor` "
        "for the following page; every `tag` given must be on a document.",
        responses=problems(422),
    )
    async def list_(
        store: StoreDep,
        limit: Annotated[int, Query(ge=1, le=MAX_PAGE_SIZE)] = 20,
        cursor: Annotated[str | None, Query(max_length=512, description="opaque")] = None,
        tag: Annotated[list[Tag], Query(max_length=MAX_TAGS)] = [],  # noqa: B006
    ) -> JSONResponse:
        docs, count, nxt = await run_in_threadpool(
            store.list, kind.name, limit=limit, cursor=cursor, tags=tag)
        return JSONResponse({"data": [public(d) for d in docs], "count": count, "next": nxt})

    @router.get(
        "/{id}", response_model=Public, summary=f"Get a {title}",
        description="With an ETag; If-None-Match answers 304 when it is current.",
        responses=problems(304, 404, 422),
    )
    async def get(id: UUID, store: StoreDep, if_none_match: IfNoneMatch = None) -> Response:
        doc = await load(store, id)
        if _none_match(if_none_match, doc.etag):
            return Response(status_code=304, headers={"ETag": doc.etag})
        return doc_response(doc)

    @router.put(
        "/{id}", response_model=Public, dependencies=json_only,
        summary=f"Replace a {title}",
        description="Full replacement; needs If-Match with the current ETag "
        "(428 without, 412 when stale). Limits as for POST.",
        responses=problems(400, 404, 409, 412, 413, 415, 422, 428, 503, 504),
    )
    async def replace(
        id: UUID, body: Create, store: StoreDep, workers: WorkersDep,  # type: ignore[valid-type]
        if_match: IfMatch = None,
    ) -> JSONResponse:
        versions = _if_match_versions(if_match)
        if versions is not None and len(versions) != 1:
            expected = _expected(versions, await load(store, id))
        else:
            expected = next(iter(versions)) if versions else None
        new = cast(_Body, body)
        genotype = await checked(new, store, workers)
        doc = await run_in_threadpool(
            store.replace, kind.name, str(id), expected, new.name, new.tags, genotype)
        return doc_response(doc)

    @router.patch(
        "/{id}", response_model=Public, dependencies=json_only,
        summary=f"Patch a {title}",
        description="A JSON merge patch (RFC 7396; application/json or "
        "application/merge-patch+json) of name, tags and genotype, validated again as a "
        "whole; needs If-Match (428 without, 412 when stale).",
        responses=problems(400, 404, 409, 412, 413, 415, 422, 428, 503, 504),
    )
    async def patch(
        id: UUID, body: Patch, store: StoreDep, workers: WorkersDep,  # type: ignore[valid-type]
        if_match: IfMatch = None,
    ) -> JSONResponse:
        versions = _if_match_versions(if_match)
        current = await load(store, id)
        expected = _expected(versions, current)
        merged = merge_patch(
            {"name": current.name, "tags": current.tags, "genotype": current.genotype},
            cast(BaseModel, body).model_dump(exclude_unset=True),
        )
        try:
            new = cast(_Body, Create.model_validate(merged))
        except ValidationError as exc:
            raise invalid(validation_problems(exc.errors(include_input=False),
                                              document=merged)) from None
        genotype = await checked(new, store, workers)
        doc = await run_in_threadpool(
            store.replace, kind.name, str(id), expected, new.name, new.tags, genotype)
        return doc_response(doc)

    @router.delete(
        "/{id}", status_code=204, summary=f"Delete a {title}",
        description="If-Match is optional; when given it must be current (412).",
        responses=problems(404, 409, 412, 422),
    )
    async def delete(id: UUID, store: StoreDep, if_match: IfMatch = None) -> Response:
        expected = None
        if _tags_in(if_match):
            expected = _expected(_if_match_versions(if_match), await load(store, id))
        await run_in_threadpool(store.delete, kind.name, str(id), expected)
        return Response(status_code=204)

    @router.get(
        "/{id}/info", response_model=kind.info_model, summary=f"Describe a {title}'s knot",
        description="The same JSON as `celtic info --json`.",
        responses=problems(404, 422, 503, 504),
    )
    async def info(id: UUID, store: StoreDep, workers: WorkersDep) -> JSONResponse:
        doc = await load(store, id)
        genotype = await prepared(kind, stored_genotype(doc), store)
        summary, _ = await workers.run(
            "info", {"kind": kind.name, "genotype": canonical_document(genotype)})
        return JSONResponse(summary)

    async def render(request: Request, store: Store, id_: UUID, fmt: Format,
                     size: int | None) -> Response:
        doc = await load(store, id_)
        genotype = await prepared(kind, stored_genotype(doc), store)
        data, etag = await render_bytes(request.app.state, kind.name, genotype, fmt, size)
        media = "image/png" if fmt == "png" else "image/svg+xml"
        return _image_response(request, data, etag, media, ID_CACHE)

    render_errors = problems(304, 404, 422, 503, 504)

    @router.get(
        "/{id}/render.svg", response_class=Response, summary=f"Render a {title} as SVG",
        description="ETag is the content hash; Cache-Control public, max-age=60.",
        responses={**_image("the SVG document", "image/svg+xml"), **render_errors},
    )
    async def render_svg(request: Request, id: UUID, store: StoreDep) -> Response:
        return await render(request, store, id, "svg", None)

    @router.get(
        "/{id}/render.png", response_class=Response, summary=f"Render a {title} as PNG",
        description=f"`size` is the longer side in pixels, {MIN_RENDER_PX}–{max_px}.",
        responses={**_image("the PNG image", "image/png"), **render_errors},
    )
    async def render_png(
        request: Request, id: UUID, store: StoreDep,
        size: Annotated[int, Query(ge=MIN_RENDER_PX, le=max_px)] = min(1024, max_px),
    ) -> Response:
        return await render(request, store, id, "png", size)

    @router.get(
        "/{id}/thumbnail.png", response_class=Response, summary=f"A {title}'s thumbnail",
        description=f"A PNG {settings.thumbnail_px} pixels on its longer side, for galleries.",
        responses={**_image("the thumbnail", "image/png"), **render_errors},
    )
    async def thumbnail(request: Request, id: UUID, store: StoreDep) -> Response:
        return await render(request, store, id, "png", settings.thumbnail_px)

    return router


def render_router(kinds: list[Kind], settings: Settings) -> APIRouter:
    """``POST /v1/render``: render a genotype of any kind without storing it."""
    router = APIRouter(prefix="/v1", tags=["render"])
    by_name = {k.name: k for k in kinds}
    models = tuple(k.render_request for k in kinds)
    Body: Any = (
        models[0] if len(models) == 1
        else Annotated[Union[models], Field(discriminator="kind")]  # noqa: UP007
    )
    max_px = settings.max_render_px

    @router.post(
        "/render", response_class=Response, dependencies=[Depends(require_json)],
        summary="Render a genotype that is not stored",
        description=f"`format` svg or png; `size` the PNG's longer side, {MIN_RENDER_PX}–{max_px}. "
        "The ETag is the content hash and the answer is cacheable forever. "
        f"Body at most {settings.max_body_bytes} bytes.",
        responses={
            **_image("the picture", "image/svg+xml", "image/png"),
            **problems(304, 400, 413, 415, 422, 503, 504),
        },
    )
    async def render(
        request: Request,
        body: Body,
        format: Format = "svg",
        size: Annotated[int, Query(ge=MIN_RENDER_PX, le=max_px)] = min(1024, max_px),
    ) -> Response:
        kind = by_name[body.kind]
        genotype = await prepared(kind, body.genotype, request.app.state.store)
        data, etag = await render_bytes(request.app.state, body.kind, genotype, format, size)
        media = "image/png" if format == "png" else "image/svg+xml"
        return _image_response(request, data, etag, media, HASH_CACHE)

    return router
