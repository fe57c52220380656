"""Methods as clients expect them: ``405`` with ``Allow``, and ``OPTIONS`` answered.

:class:`AllowedMethods` is an ASGI middleware that looks up, before routing, which
methods the request's path has — the union over every route whose path matches,
since one path (``/v1/designs``) is served by one route per method. A method the
path lacks answers ``405`` with ``Allow`` and a problem document (the router's
own 405 would list the methods of only one of those routes); ``OPTIONS`` answers
``204`` with ``Allow``. A path no route matches goes on to the router (and its
404). Nothing here knows a route: it reads the app's router.

CORS is not done here (no ``Access-Control-*`` headers).
"""

from __future__ import annotations

from starlette.responses import Response
from starlette.routing import BaseRoute, Match
from starlette.types import ASGIApp, Receive, Scope, Send

from service.api.problems import problem_response

__all__ = ["CANDIDATES", "AllowedMethods", "allowed_methods"]

#: The methods a path may have (RFC 9110 §9.3 and PATCH); ``OPTIONS`` among them in
#: case a route answers it itself.
CANDIDATES = ("GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS")


def allowed_methods(routes: list[BaseRoute], scope: Scope) -> set[str] | None:
    """The methods some route answers at ``scope``'s path; None when no route's path
    matches (the router's 404 follows).

    Found by asking each route whether it would take the request with each method
    (``BaseRoute.matches``), the router's own test: routes may be nested routers
    that hold no list of methods of their own.
    """
    known = False
    methods = set()
    for method in CANDIDATES:
        probe = {**scope, "method": method}
        for route in routes:
            match, _ = route.matches(probe)
            known = known or match != Match.NONE
            if match == Match.FULL:
                methods.add(method)
                break
    return methods if known else None


def _routed(routes: list[BaseRoute], scope: Scope) -> bool:
    """Whether some route takes the request as it is."""
    return any(route.matches(scope)[0] == Match.FULL for route in routes)


class AllowedMethods:
    """ASGI middleware: ``405`` with ``Allow`` for a method the path lacks, ``204`` with
    ``Allow`` for ``OPTIONS``."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        routes = scope["app"].router.routes
        methods = None if _routed(routes, scope) else allowed_methods(routes, scope)
        if methods is None:
            await self.app(scope, receive, send)
            return
        method = scope["method"]
        allow = ", ".join(sorted(methods | {"OPTIONS"}))
        if method == "OPTIONS":
            response = Response(status_code=204, headers={"Allow": allow})
        else:
            response = problem_response(
                405, f"{method} is not allowed on {scope['path']}: it allows {allow}",
                slug="method-not-allowed", headers={"Allow": allow})
        await response(scope, receive, send)
