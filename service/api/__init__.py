"""The HTTP API: routes, their dependencies, and every error as a problem document.

Only this room knows FastAPI and HTTP. The routes call the rooms below it —
:mod:`service.storage` (documents and tags), :mod:`service.rendering` (pictures,
in worker processes), :mod:`service.jobs` (evolution) — and the domain errors
those raise are mapped to problem documents in one place, :mod:`service.api.problems`.
"""
