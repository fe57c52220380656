"""``/docs`` (Swagger UI) and ``/redoc`` that work offline: their assets come from here.

FastAPI's own pages load Swagger UI and ReDoc from a CDN, so without the internet
they are blank. :func:`serve_docs_offline` replaces them with the same pages
whose scripts, style sheet and icon are served by this server from the
``fastapi-offline`` package (which ships Swagger UI's and ReDoc's builds), under
``/docs/assets/<its version>/`` — cacheable for good, since a new build comes with
a new version. Nothing on the pages names another origin: Swagger UI's online
validator badge is off, ReDoc's Google fonts are not loaded, and a
Content-Security-Policy keeps the browser on this origin — ReDoc's bundle would
fetch its attribution logo from its own CDN (and hides it when it cannot).
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import version
from importlib.resources import files

from fastapi import APIRouter, FastAPI, Request
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html
from fastapi.responses import HTMLResponse, Response
from starlette.routing import Route

from service.api.problems import problem_response

__all__ = ["ASSETS", "assets_url", "serve_docs_offline"]

#: The files of fastapi-offline's ``static`` directory the pages use, with their types.
ASSETS = {
    "swagger-ui-bundle.js": "text/javascript",
    "swagger-ui.css": "text/css",
    "redoc.standalone.js": "text/javascript",
    "favicon.png": "image/png",
}
#: Assets under a versioned path never change.
_ASSET_CACHE = "public, max-age=31536000, immutable"
#: This origin only. The pages' own inline script (Swagger UI's start) and the styles
#: both UIs inject need 'unsafe-inline'; the pages hold nothing a client wrote. ReDoc
#: runs its search in a worker made from a blob.
_CSP = ("default-src 'self'; script-src 'self' 'unsafe-inline'; "
        "style-src 'self' 'unsafe-inline'; img-src 'self' data:; font-src 'self' data:; "
        "worker-src 'self' blob:; connect-src 'self'; base-uri 'none'; frame-ancestors 'none'")


@cache
def _asset(name: str) -> bytes:
    """One asset's bytes, read once per process (Swagger UI's bundle is 1.5 MB)."""
    return (files("fastapi_offline") / "static" / name).read_bytes()


def assets_url(root_path: str = "") -> str:
    """Where the assets are served: versioned by the package that ships them."""
    return f"{root_path}/docs/assets/{version('fastapi-offline')}"


def serve_docs_offline(app: FastAPI) -> None:
    """Swap FastAPI's CDN-loading ``docs_url`` and ``redoc_url`` pages for offline ones."""
    pages = {app.docs_url, app.redoc_url} - {None}
    # FastAPI added its pages when the app was made; the first route that matches a
    # path wins, so they are taken out rather than shadowed.
    app.router.routes[:] = [r for r in app.router.routes
                            if not (isinstance(r, Route) and r.path in pages)]
    app.include_router(_docs_router(app))


def _offline(page: HTMLResponse) -> HTMLResponse:
    page.headers["Content-Security-Policy"] = _CSP
    return page


def _docs_router(app: FastAPI) -> APIRouter:
    router = APIRouter(include_in_schema=False)

    def base(request: Request) -> tuple[str, str]:
        root = request.scope.get("root_path", "").rstrip("/")
        return root + (app.openapi_url or ""), assets_url(root)

    if app.openapi_url and app.docs_url:

        @router.get(app.docs_url)
        async def swagger_ui(request: Request) -> HTMLResponse:
            openapi, here = base(request)
            return _offline(get_swagger_ui_html(
                openapi_url=openapi, title=f"{app.title} - Swagger UI",
                swagger_js_url=f"{here}/swagger-ui-bundle.js",
                swagger_css_url=f"{here}/swagger-ui.css",
                swagger_favicon_url=f"{here}/favicon.png",
                oauth2_redirect_url=app.swagger_ui_oauth2_redirect_url,
                init_oauth=app.swagger_ui_init_oauth,
                # The online validator would send the document elsewhere for a badge.
                swagger_ui_parameters={"validatorUrl": None, **(app.swagger_ui_parameters or {})},
            ))

    if app.openapi_url and app.redoc_url:

        @router.get(app.redoc_url)
        async def redoc(request: Request) -> HTMLResponse:
            openapi, here = base(request)
            return _offline(get_redoc_html(
                openapi_url=openapi, title=f"{app.title} - ReDoc",
                redoc_js_url=f"{here}/redoc.standalone.js",
                redoc_favicon_url=f"{here}/favicon.png", with_google_fonts=False,
            ))

    @router.get(assets_url() + "/{name}")
    async def asset(name: str) -> Response:
        if name not in ASSETS:
            return problem_response(404, f"no documentation asset {name}", slug="not-found")
        return Response(_asset(name), media_type=ASSETS[name],
                        headers={"Cache-Control": _ASSET_CACHE})

    return router
