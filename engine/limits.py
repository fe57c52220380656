"""The engine's own limits that callers check before asking for work.

A module of constants, importing nothing: the server checks a request against
them without importing the renderer.
"""

__all__ = ["MAX_PNG_SIDE"]

#: Longest side of any PNG, in pixels (``size`` is the longer side): a time and memory
#: bound, 4096² RGBA is 64 MiB.
MAX_PNG_SIDE = 4096
