"""The built-in sleeves and forms, shipped as JSON genotypes in ``data/``.

Each ``data/*.json`` file is ``{"kind": "sleeves" | "forms", "genotype": {...}}``
— the same document ``POST /v1/render`` accepts. They are read once, validated
by the schemas, and handed out as fresh copies (so callers may mutate them).
"""

from __future__ import annotations

import copy
import json
from functools import cache
from importlib import resources
from typing import Any

from pydantic import BaseModel

from schemas.form import FormGenotype
from schemas.sleeve import SleeveGenotype

from .form import Form, form_from_dict
from .lines import ElementError
from .sleeve import Sleeve, sleeve_from_dict

__all__ = [
    "builtin_documents",
    "builtin_form",
    "builtin_forms",
    "builtin_sleeve",
    "builtin_sleeves",
]

_KINDS: dict[str, type[BaseModel]] = {"sleeves": SleeveGenotype, "forms": FormGenotype}


@cache
def _load() -> dict[str, dict[str, dict[str, Any]]]:
    out: dict[str, dict[str, dict[str, Any]]] = {"sleeves": {}, "forms": {}}
    data = resources.files(__package__) / "data"
    for entry in sorted(data.iterdir(), key=lambda e: e.name):
        if not entry.name.endswith(".json"):
            continue
        doc = json.loads(entry.read_text(encoding="utf-8"))
        kind = doc["kind"]
        genotype = _KINDS[kind].model_validate(doc["genotype"]).model_dump(exclude_none=True)
        out[kind][genotype["name"]] = genotype
    return out


def builtin_documents() -> list[dict[str, Any]]:
    """Every built-in as ``{"kind", "genotype"}``, sleeves then forms, by name."""
    docs = _load()
    return [{"kind": k, "genotype": copy.deepcopy(g)}
            for k in ("sleeves", "forms") for _, g in sorted(docs[k].items())]


def builtin_sleeves() -> dict[str, dict[str, Any]]:
    """name → sleeve genotype (fresh copies)."""
    return copy.deepcopy(_load()["sleeves"])


def builtin_forms() -> dict[str, dict[str, Any]]:
    """name → form genotype (fresh copies)."""
    return copy.deepcopy(_load()["forms"])


def builtin_sleeve(name: str) -> Sleeve:
    """The built-in sleeve ``name`` as an engine :class:`Sleeve`."""
    if name not in _load()["sleeves"]:
        raise ElementError(f"there is no built-in sleeve {name!r}")
    return sleeve_from_dict(_load()["sleeves"][name])


def builtin_form(name: str) -> Form:
    """The built-in form ``name`` as an engine :class:`Form`."""
    if name not in _load()["forms"]:
        raise ElementError(f"there is no built-in form {name!r}")
    return form_from_dict(_load()["forms"][name])
