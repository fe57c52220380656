"""The generation loop: determinism in pairs, resuming from JSON, NSGA-II, guidance."""

from __future__ import annotations

import json

import pytest

from engine.evolution.layouts import layout_for
from engine.evolution.loop import result, run, start, step
from engine.evolution.maps import SerialMap
from schemas.design import DesignGenotype
from schemas.evolution import JobSpec

ISSUE_SPEC = {"kind": "designs", "population": 20, "generations": 5, "seed": 1,
              "init": {"grid": {"width": 6, "height": 6}},
              "fitness": {"single_cord": 1.0, "curvature": 1.0, "grid_fit": 1.0}}


def _spec(**over) -> JobSpec:
    base = {"kind": "designs", "population": 8, "generations": 3, "seed": 7,
            "init": {"grid": {"width": 4, "height": 3}},
            "fitness": {"single_cord": 1.0, "curvature": 0.5, "grid_fit": 1.0}}
    return JobSpec.model_validate(base | over)


#: The engine's name of each kind a spec names (what service.kinds maps it to).
ENGINE_KIND = {"designs": "design", "guide-curves": "guide"}


def _final(spec: JobSpec, **kw) -> dict:
    layout = layout_for(ENGINE_KIND[spec.kind], spec.init, None)
    *_, last = run(spec, layout, [], SerialMap(), **kw)
    return last


def _canon(state: dict) -> str:
    return json.dumps(result(state), sort_keys=True)


def test_the_issue_spec_runs_and_improves():
    spec = JobSpec.model_validate(ISSUE_SPEC)
    last = _final(spec)
    book = last["logbook"]
    assert [e["generation"] for e in book] == list(range(6))
    assert book[-1]["best"] >= book[0]["best"]
    assert book[-1]["mean"] > book[0]["mean"]
    assert len(last["population"]) == 20 and len(last["hall_of_fame"]) == 10
    best = last["hall_of_fame"][0]
    DesignGenotype.model_validate(best["doc"])
    assert best["fitness"] == max(r["fitness"] for r in last["hall_of_fame"])
    # single_cord weighs as much as the rest: the best design is one cord
    assert best["costs"]["cords"] == 1.0


def test_same_seed_same_result_other_seed_other_result():
    a, b = _final(_spec()), _final(_spec())
    assert _canon(a) == _canon(b)
    assert _canon(a) != _canon(_final(_spec(seed=8)))


def test_resuming_from_a_json_checkpoint_gives_the_uninterrupted_result():
    spec = _spec(generations=4)
    layout = layout_for(ENGINE_KIND[spec.kind], spec.init, None)
    whole = _final(spec)
    states = run(spec, layout, [], SerialMap())
    next(states), next(states)
    checkpoint = json.dumps(next(states))  # generation 2
    # Disturb both global generators DEAP reads, as another job in the process would.
    import random

    import numpy as np
    random.seed(12345)
    np.random.seed(54321)  # noqa: NPY002 - DEAP reads it
    *_, resumed = run(spec, layout, [], SerialMap(), state=json.loads(checkpoint))
    assert _canon(resumed) == _canon(whole)


def test_lineage_points_at_earlier_individuals():
    last = _final(_spec())
    for r in last["population"]:
        gen = int(r["key"].split("-")[0][1:])
        assert r["generation"] == gen
        for p in r["parents"]:
            assert int(p.split("-")[0][1:]) < gen
        assert (r["operator"] in ("initial", "random")) == (gen == 0)


def test_nsga2_keeps_a_pareto_front_of_the_population():
    spec = _spec(algorithm="nsga2", fitness={"single_cord": 1.0, "curvature": 1.0})
    last = _final(spec)
    keys = {r["key"] for r in last["population"]}
    assert last["pareto_front"] and set(last["pareto_front"]) <= keys
    front = [r for r in last["population"] if r["key"] in last["pareto_front"]]
    for a in front:  # no member of the front is dominated by another individual
        for b in last["population"]:
            sa, sb = a["scores"], b["scores"]
            assert not (all(sb[t] >= sa[t] for t in sa) and any(sb[t] > sa[t] for t in sa))


def test_the_designers_pick_is_the_only_parents():
    spec = _spec(interactive=True, fitness={"grid_fit": 1.0, "designer": 1.0})
    layout = layout_for(ENGINE_KIND[spec.kind], spec.init, None)
    s0 = start(spec, layout, [], SerialMap())
    picked = [s0["population"][3]["key"], s0["population"][5]["key"]]
    s1 = step(s0, spec, layout, SerialMap(), choice={"parents": picked,
                                                     "ratings": {picked[0]: 1.0}})
    for key in s1["offspring"]:
        rec = next((r for r in s1["population"] if r["key"] == key), None)
        if rec is not None:
            assert set(rec["parents"]) <= set(picked)
    rated = next(r for r in s1["population"] + s1["hall_of_fame"] if r["key"] == picked[0])
    assert rated["scores"]["designer"] == pytest.approx(1.0)


def test_initial_documents_seed_the_population():
    spec = _spec()
    doc = {"grid": {"width": 4, "height": 3, "breaks": [{"at": [3, 2]}]}}
    layout = layout_for(ENGINE_KIND[spec.kind], spec.init, doc)
    s0 = start(spec, layout, [doc], SerialMap())
    first = s0["population"][0]
    assert first["operator"] == "initial"
    assert first["doc"]["grid"]["breaks"] == [{"at": [3, 2]}]


@pytest.mark.parametrize("kind,template,fitness", [
    ("guide-curves", {"type": "curvature", "kappa": [0.2, 1.0, -0.8, 0.1], "length": 7.0},
     {"curvature": 1.0, "grid_fit": 1.0}),
    ("guide-curves", {"type": "spline", "points": [[0, 0], [2, 2], [4, 0], [6, 2]]},
     {"curvature": 1.0, "symmetry": 1.0, "novelty": 0.2}),
])
def test_guide_curves_evolve_toward_less_bending(kind, template, fitness):
    spec = JobSpec.model_validate({"kind": kind, "population": 10, "generations": 4,
                                   "seed": 3, "init": {"template": template, "frame": [8, 6]},
                                   "fitness": fitness})
    last = _final(spec, context={"frame": [0, 0, 8, 6]})
    book = last["logbook"]
    assert book[-1]["mean"] > book[0]["mean"]
    assert all(r["error"] is None for r in last["population"])
