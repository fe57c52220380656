"""The one canonical JSON form of a document: what is hashed, compared and sent.

Keys sorted, no whitespace, text as UTF-8 (not ``\\u`` escapes), no NaN or
infinities: documents equal as JSON values have equal canonical text, so a hash
of it is a content address (render cache keys and ETags, a job spec's
idempotency hash).
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel

__all__ = ["canonical_document", "canonical_json"]


def canonical_json(value: Any) -> str:
    """``value`` (JSON data) as canonical JSON text."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                      allow_nan=False)


def canonical_document(model: BaseModel) -> str:
    """A validated document as canonical JSON: its defaults filled in."""
    return canonical_json(model.model_dump(mode="json"))
