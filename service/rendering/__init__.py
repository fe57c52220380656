"""Rendering for the API: the worker processes that do the engine's heavy work, their
wire protocol and tasks, and the cache of rendered pictures.

Every computation a client can trigger runs in a worker process that can be killed
(:mod:`service.rendering.pool`, :mod:`service.rendering.worker_main`); the server
side awaits it from asyncio (:mod:`service.rendering.render`).
"""
