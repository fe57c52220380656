"""The built-in sleeves and forms, shipped as JSON genotypes in ``data/``.

Each ``data/*.json`` file is ``{"kind": "sleeves" | "forms", "genotype": {...}}``
— the same document ``POST /v1/render`` accepts. They are read once, validated
by the schemas, and handed out as fresh copies (so callers may mutate them), or
as engine objects (:func:`builtin_sleeve`, :func:`builtin_form`), made through
:mod:`engine.adapters.from_schemas`.
"""

from __future__ import annotations

import copy
import json
from functools import cache
from importlib import resources
from typing import Any

from pydantic import BaseModel

from engine.adapters.from_schemas import form_from_dict, sleeve_from_dict
from schemas.form import FormGenotype
from schemas.sleeve import SleeveGenotype

from .form import Form
from .lines import ElementError
from .sleeve import Sleeve

__all__ = [
    "builtin_form",
    "builtin_forms",
    "builtin_sleeve",
    "builtin_sleeve_objects",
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


@cache
def builtin_sleeve_objects() -> dict[str, Sleeve]:
    """name → every built-in sleeve as an engine :class:`Sleeve`, made once (a sleeve
    is a value: fitting it changes nothing)."""
    return {name: sleeve_from_dict(doc) for name, doc in _load()["sleeves"].items()}


def builtin_form(name: str) -> Form:
    """The built-in form ``name`` as an engine :class:`Form`."""
    if name not in _load()["forms"]:
        raise ElementError(f"there is no built-in form {name!r}")
    return form_from_dict(_load()["forms"][name])
