"""How a validation error is told: where (a JSON pointer) and what (pydantic's message).

One place for the two things every caller of pydantic needs when it reports an
error — the HTTP problem documents, the engine's element errors, the command
lines:

* :func:`json_pointer` — an error's ``loc`` as an RFC 6901 pointer
  (``("genotype", "grid", "breaks", 0, "at")`` → ``/genotype/grid/breaks/0/at``;
  ``~`` and ``/`` in a key escaped as ``~0`` and ``~1``);
* :func:`document_path` — the ``loc`` without the tags pydantic puts in it for a
  tagged union (``("genotype", "spline", "points")`` for a spline guide's points:
  ``spline`` is the guide's ``type``, not a key), found by following the document;
* :func:`error_message` — the message without the ``"Value error, "`` or
  ``"Assertion failed, "`` that pydantic puts before the text of a validator's
  ``ValueError`` or ``assert``;
* :func:`error_line` — ``"<pointer>: <message>"``, one line.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

__all__ = ["DISCRIMINATORS", "document_path", "error_line", "error_message", "json_pointer"]

#: What pydantic writes before the text of an exception raised in a validator.
_PREFIXES = ("Value error, ", "Assertion failed, ")

#: The fields the tagged unions of these schemas are told apart by: ``type`` (guide
#: curves, composition elements) and ``kind`` (the body of ``POST /v1/render``).
DISCRIMINATORS = ("type", "kind")

#: ``document_path`` without a document: nothing to follow, the location as it is.
_UNKNOWN = object()


def document_path(loc: Iterable[Any], document: Any = _UNKNOWN) -> list[Any]:
    """``loc`` as a path into ``document``: a part that is the tag of the union the
    document's object at that point was validated as (its ``type`` or ``kind``) is
    left out. Pydantic puts the tag first, then the member's own fields, so at most
    one part is left out per object: ``("design", "design")`` in a design element
    ``{"type": "design", "design": {...}}`` is the tag, then the key.
    """
    parts = list(loc)
    if document is _UNKNOWN:
        return parts
    out: list[Any] = []
    node, untagged = document, None
    for part in parts:
        if (isinstance(node, Mapping) and node is not untagged and isinstance(part, str)
                and any(node.get(d) == part for d in DISCRIMINATORS)):
            untagged = node
            continue
        out.append(part)
        if isinstance(node, Mapping):
            node = node.get(part)
        elif isinstance(node, list) and isinstance(part, int) and -len(node) <= part < len(node):
            node = node[part]
        else:
            node = None
    return out


def json_pointer(parts: Iterable[Any]) -> str:
    """The RFC 6901 pointer of a location; ``""`` is the whole document."""
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in parts)


def error_message(error: Mapping[str, Any]) -> str:
    """A pydantic error's message as a validator wrote it."""
    message = str(error.get("msg") or "invalid")
    for prefix in _PREFIXES:
        if message.startswith(prefix):
            return message[len(prefix):]
    return message


def error_line(error: Mapping[str, Any], whole: str = "the document",
               document: Any = _UNKNOWN) -> str:
    """``"<pointer>: <message>"``; an error of the whole document is named ``whole``.

    With the validated ``document`` the pointer leaves union tags out
    (:func:`document_path`).
    """
    pointer = json_pointer(document_path(error.get("loc", ()), document))
    return f"{pointer or whole}: {error_message(error)}"
