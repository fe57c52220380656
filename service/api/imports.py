"""``POST /v1/forms/import-svg``: a designer's line art becomes a stored form.

The body is an SVG document (``image/svg+xml``, at most the body limit). The
engine parses it with defusedxml and accepts geometry only — no entities, no
external references, no scripts, and nothing is ever fetched
(:func:`engine.elements.svg_import.form_from_svg`); every refusal is a 422
problem naming what was wrong. The form is validated and stored like any
other (201, ``Location``, ``ETag``).
"""

from typing import Annotated

from fastapi import APIRouter, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse

from schemas.api import MAX_TAGS, Name, Tag
from service.api.dependencies import StoreDep, WorkersDep, problems
from service.api.problems import ProblemException, field_problem
from service.kinds import FORMS
from service.settings import Settings

__all__ = ["SVG_MEDIA_TYPES", "import_router"]

#: What a client may call the body.
SVG_MEDIA_TYPES = ("image/svg+xml",)


def import_router(settings: Settings) -> APIRouter:
    router = APIRouter(prefix="/v1/forms", tags=["forms"])

    @router.post(
        "/import-svg", status_code=201, summary="Import a form from SVG line art",
        description="The body is SVG (`image/svg+xml`, at most "
        f"{settings.max_body_bytes} bytes): the path with `id=\"symmetry\"` is the skeleton, "
        "the other paths, lines, polylines and polygons of class `exterior` or `interior` "
        "become distance functions along it. Entities, external references, scripts, "
        "images and event attributes are refused (422); nothing is fetched.\n\n"
        "The importer's limits (`engine.elements.svg_limits`), each checked before the "
        "work it bounds and refused with a 422 naming it: nesting depth `MAX_DEPTH` (64 "
        "levels, the root `<svg>` being 1); elements `MAX_ELEMENTS` (5000); an attribute "
        "value `MAX_ATTRIBUTE_CHARS` (10000 characters), path data (`d`, `points`) "
        "`MAX_PATH_DATA_CHARS` (400000); path commands in the drawing `MAX_PATH_COMMANDS` "
        "(100000); points of one element `MAX_ELEMENT_POINTS` (20000, a curve or arc "
        "making 24), of the drawing `MAX_POINTS` (200000); every number's magnitude "
        "`MAX_COORDINATE` (1e9: `1e308`, `inf` and `nan` are refused); operations in one "
        "`transform` `MAX_TRANSFORMS` (32), none singular (`scale(0)`); line points × "
        "skeleton segments `MAX_PROJECTION_PAIRS` (50000000); and the form's own limits, "
        "256 lines and a symmetry at most 1000 long.",
        responses={
            201: {"description": "the stored form", "model": FORMS.public},
            **problems(413, 415, 422, 503, 504),
        },
        # The route reads its body itself, so FastAPI cannot see it: declared here.
        openapi_extra={"requestBody": {
            "required": True, "description": "the SVG line art, as a document",
            "content": {m: {"schema": {"type": "string"}} for m in SVG_MEDIA_TYPES}}},
    )
    async def import_svg(
        request: Request,
        store: StoreDep,
        workers: WorkersDep,
        name: Annotated[Name, Query()] = "imported",
        tag: Annotated[list[Tag], Query(max_length=MAX_TAGS)] = [],  # noqa: B006
    ) -> JSONResponse:
        media = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if media not in SVG_MEDIA_TYPES:
            raise ProblemException(
                415, f"the body must be image/svg+xml, not {media or 'untyped'}",
                slug="unsupported-media-type",
                errors=[field_problem("Content-Type", "not SVG", limit="image/svg+xml",
                                      where="header")],
            )
        body = await request.body()
        # Parsed and projected in a worker: a hostile drawing costs a killable process.
        genotype, _ = await workers.run("import_svg", {"name": name}, body)
        doc = await run_in_threadpool(store.create, FORMS.name, name, sorted(set(tag)), genotype)
        public = FORMS.public.model_validate(doc.__dict__).model_dump(mode="json")
        return JSONResponse(public, status_code=201,
                            headers={"ETag": doc.etag, "Location": f"/v1/forms/{doc.id}"})

    return router
