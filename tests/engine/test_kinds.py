"""The registry of kinds: every kind declared once, with every capability, and each works."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from pydantic import BaseModel

from engine.evolution.evaluate import evaluate
from engine.evolution.genome import GenomeError, Layout
from engine.evolution.layouts import layout_for
from engine.kinds import CAPABILITIES, KINDS, Deferred, Kind, UnknownKind, kind_named
from schemas.evolution import Init

#: A small document of every kind, and the job ``init`` that evolves it.
EXAMPLES = {
    "design": ({"grid": {"width": 3, "height": 2}}, Init(grid={"width": 3, "height": 2})),
    "guide": ({"type": "spline", "points": [[0, 0], [2, 2], [4, 0], [6, 2]]}, None),
    "sleeve": ({"name": "two-lines", "lines": [
        {"s": [0, 1], "d": [-0.5, -0.5], "exterior": True},
        {"s": [0, 1], "d": [0.5, 0.5], "exterior": True},
        {"s": [0, 0.5, 1], "d": [0.1, 0.2, 0.1]}]}, None),
    "form": ({"name": "stroke", "symmetry": {"length": 4}, "lines": [
        {"s": [0, 2, 4], "d": [0.0, 0.4, 0.0], "exterior": True},
        {"s": [0, 2, 4], "d": [0.0, -0.4, 0.0], "exterior": True}],
        "segments": [{"start": 0, "end": 4, "kind": "stretch"}]}, None),
    "composition": ({"elements": [
        {"type": "guide", "guide": {"type": "spline", "points": [[0, 0], [2, 3], [4, 0], [6, 3]]}},
        {"type": "design", "design": {"grid": {"width": 2, "height": 2}},
         "offset": [2.0, -1.0]}]}, None),
}


def test_every_kind_is_declared_once_by_its_engine_name():
    assert list(KINDS) == ["design", "guide", "sleeve", "form", "composition"]
    assert all(name == kind.name for name, kind in KINDS.items())
    assert len({kind.schema for kind in KINDS.values()}) == len(KINDS)
    # URL names are the service's (service.kinds): none is an engine name.
    assert not {"designs", "guide-curves", "sleeves", "forms", "compositions"} & set(KINDS)


@pytest.mark.parametrize("name", sorted(KINDS))
def test_every_kind_has_every_capability(name):
    kind = KINDS[name]
    assert issubclass(kind.schema, BaseModel) and kind.title
    assert set(CAPABILITIES) == {"check", "info", "render_svg", "render_png", "costs", "layout"}
    for capability in CAPABILITIES:
        fn = getattr(kind, capability)
        assert callable(fn), capability
        if isinstance(fn, Deferred):  # it names a function that exists
            assert inspect.isfunction(fn.resolve()), (capability, fn)
    if kind.builtins is not None:
        assert isinstance(kind.builtins, Deferred) and inspect.isfunction(kind.builtins.resolve())


def test_the_examples_cover_every_kind():
    # A kind added to the registry needs an example here, so the capabilities below run.
    assert set(EXAMPLES) == set(KINDS)


@pytest.mark.parametrize("name", sorted(KINDS))
def test_every_capability_of_every_kind_works(name):
    kind, (doc, init) = KINDS[name], EXAMPLES[name]
    genotype = kind.schema.model_validate(doc)
    kind.check(genotype)
    assert isinstance(kind.info(genotype), dict)
    assert kind.render_svg(genotype).startswith("<")
    assert kind.render_png(genotype, 24).startswith(b"\x89PNG")
    res = evaluate(name, genotype.model_dump(mode="json"), ["curvature", "grid_fit"],
                   {"frame": [0, 0, 8, 8]})
    assert res["error"] is None and set(res["costs"]) >= {"curvature", "grid_fit"}
    layout = layout_for(name, init or Init(template=doc), None)
    assert isinstance(layout, Layout) and layout.kind == name and len(layout) > 0
    kind.schema.model_validate(layout.decode(layout.random(np.random.default_rng(0), 0.5)))


def test_builtins_are_the_sleeves_and_forms():
    with_builtins = {name for name, kind in KINDS.items() if kind.builtins is not None}
    assert with_builtins == {"sleeve", "form"}
    for name in with_builtins:
        kind = KINDS[name]
        for genotype in kind.builtins().values():  # type: ignore[misc]
            kind.check(kind.schema.model_validate(genotype))


def test_an_unknown_kind_is_named_with_those_there_are():
    assert kind_named("guide") is KINDS["guide"]
    with pytest.raises(UnknownKind, match=r"'guide-curves'.*composition"):
        kind_named("guide-curves")
    with pytest.raises(UnknownKind):
        evaluate("designs", {}, ["curvature"])
    with pytest.raises(GenomeError, match="cannot evolve"):
        layout_for("designs", Init(grid={"width": 2, "height": 2}), None)


def test_kinds_are_plain_values():
    assert all(isinstance(kind, Kind) for kind in KINDS.values())
    with pytest.raises(AttributeError):
        KINDS["design"].name = "other"  # type: ignore[misc]
