"""Genome layouts and DEAP operators always give valid genotypes (hypothesis)."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.evolution.genome import GenomeError
from engine.evolution.layouts import internal_sites, layout_for
from engine.evolution.operators import crossover, mutate, vary
from schemas.composition import CompositionGenotype
from schemas.design import DesignGenotype
from schemas.evolution import Init, Operators
from schemas.form import FormGenotype
from schemas.guide import GuideCurveGenotype
from schemas.sleeve import SleeveGenotype
from schemas.style import Style
from tests.strategies import examples

DATA = Path(__file__).parents[2] / "engine" / "elements" / "data"
GALLERY = Path(__file__).parents[2] / "docs" / "gallery"


def _doc(name: str) -> dict:
    return json.loads((DATA / f"{name}.json").read_text())["genotype"]


TEMPLATES = {  # by the engine's names of the kinds (engine.kinds)
    "guide": [
        {"type": "curvature", "kappa": [0.0, 0.8, -0.6, 0.3], "length": 6.0},
        {"type": "curvature", "kappa": [0.5, 0.9, 0.4], "torsion": [0.2, -0.1, 0.0],
         "length": 5.0},
        {"type": "spline", "points": [[0, 0, 0.2], [2, 1, 0.5], [4, -1, 0.8], [6, 0, 0.3]]},
        {"type": "spiral", "form": "triskele"},
        {"type": "lattice", "width": 5, "height": 4, "steps": 30, "seed": 3},
    ],
    "sleeve": [_doc("chevron-left"), _doc("double-line")],
    "form": [_doc("serpent"), _doc("bird")],
    "composition": [json.loads((GALLERY / "03-serpent-on-a-mirror-curve.json").read_text())
                     ["genotype"]],
}
SCHEMA = {"design": DesignGenotype, "guide": GuideCurveGenotype,
          "sleeve": SleeveGenotype, "form": FormGenotype, "composition": CompositionGenotype}
CASES = [("design", None)] + [(k, i) for k, ts in TEMPLATES.items() for i in range(len(ts))]


def _layout(kind: str, index: int | None):
    if kind == "design":
        return layout_for(kind, Init(grid={"width": 4, "height": 3}), None)
    return layout_for(kind, Init(template=TEMPLATES[kind][index]), None)


@pytest.mark.parametrize("kind,index", CASES)
@settings(max_examples=examples(0.15))
@given(seed=st.integers(0, 2**32 - 1), indpb=st.floats(0.05, 1.0), eta=st.floats(0.5, 100))
def test_random_crossed_and_mutated_genomes_decode_to_valid_genotypes(kind, index, seed,
                                                                        indpb, eta):
    layout = _layout(kind, index)
    rng = np.random.default_rng(seed)
    random.seed(seed)
    ops = Operators(indpb=indpb, eta=eta)
    a, b = layout.random(rng, 1.0), layout.random(rng, 0.5)
    for how in ("one_point", "two_point", "uniform"):
        x, y = crossover(a, b, how, indpb)
        for g in (x, y, mutate(x, layout, ops)):
            assert len(g) == len(layout)
            assert all(gene.low <= v <= gene.high for gene, v in zip(layout.genes, g,
                                                                      strict=True))
            SCHEMA[kind].model_validate(layout.decode(g))


@settings(max_examples=examples(0.3))
@given(seed=st.integers(0, 2**32 - 1))
def test_design_genomes_round_trip(seed):
    layout = _layout("design", None)
    g = layout.random(np.random.default_rng(seed), 1.0)
    doc = layout.decode(g)  # repaired: the genome of the document may differ from g
    assert layout.decode(layout.encode(doc)) == doc
    assert layout.encode(layout.decode(layout.encode(doc))) == layout.encode(doc)


def test_design_layout_has_a_gene_per_internal_site_and_style_genes():
    layout = layout_for("design", Init(grid={"width": 6, "height": 6}), None)
    assert len(internal_sites(6, 6)) == 2 * 6 * 6 - 6 - 6
    assert len(layout) == len(internal_sites(6, 6)) + 4  # width, gap, corner, flip
    fixed = layout_for("design", Init(grid={"width": 6, "height": 6},
                                      style={"cord_width": 0.3, "corner": "pointed"}), None)
    assert len(fixed) == len(layout) - 2
    doc = fixed.decode(fixed.random(np.random.default_rng(0), 1.0))
    assert doc["style"]["cord_width"] == 0.3 and doc["style"]["corner"] == "pointed"


def test_repair_keeps_the_style_within_its_rules():
    layout = _layout("design", None)
    g = layout.encode(layout.template)
    names = [gene.path for gene in layout.genes]
    g[names.index(("style", "cord_width"))] = 0.42
    g[names.index(("style", "gap"))] = 0.14
    st_ = layout.decode(g)["style"]
    assert 2 * st_["cord_width"] + st_["outline_width"] + st_["gap"] <= 0.92 + 1e-9
    Style.model_validate(st_)  # both of the schema's rules (corners, cords beside breaks)


def test_documents_of_another_shape_are_refused():
    layout = _layout("design", None)
    with pytest.raises(GenomeError, match="shape"):
        layout.encode({"grid": {"width": 5, "height": 3}, "style": {}})
    with pytest.raises(GenomeError, match="nothing to evolve"):
        layout_for("guide", Init(template={"type": "mirror", "design": {
            "grid": {"width": 2, "height": 2}}}), None)


def test_vary_records_parents_and_operators():
    layout = _layout("design", None)
    rng = np.random.default_rng(1)
    random.seed(1)
    parents = [(f"p{i}", layout.random(rng, 1.0)) for i in range(5)]
    kids = vary(parents, 200, layout, Operators(cxpb=0.5, mutpb=0.3))
    ops = {k.operator for k in kids}
    assert ops == {"crossover", "mutation", "reproduction"}
    keys = {k for k, _ in parents}
    for k in kids:
        assert set(k.parents) <= keys
        assert len(k.parents) == (2 if k.operator == "crossover" else 1)
    share = sum(k.operator == "crossover" for k in kids) / len(kids)
    assert 0.35 < share < 0.65
