"""The generation loop, shaped like DEAP's ``eaMuPlusLambda``, one step at a time.

:func:`start` makes and evaluates generation 0; :func:`step` breeds λ offspring
from the population (by DEAP's ``selTournament``, or from the designer's pick),
evaluates them through a pluggable map and keeps μ survivors (``selBest`` for
the weighted sum, ``selNSGA2`` for several objectives). Between steps the whole
run is a JSON document (:class:`RunState`): population, hall of fame, logbook
and the states of both random generators — so a runner can checkpoint, report
and cancel after every generation, and a run resumed from a checkpoint ends
exactly where an uninterrupted one does.

Randomness: DEAP draws from the global :mod:`random` and ``numpy.random``; each
step sets both from the state first and saves them after, so the result
depends on the spec and seed alone, whatever else the process ran between steps.
No ``deap.creator``: the fitness and individual classes are defined here.
"""

from __future__ import annotations

import json
import math
import random
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from deap import base, tools

from schemas.evolution import JobSpec

from . import terms as T
from .evaluate import FAILED_COST, POPULATION_TERMS
from .genome import Layout
from .operators import Child, vary

__all__ = ["MAX_OBJECTIVES", "Choice", "Fitness", "Individual", "RunState", "run", "start",
           "step"]

#: Most objectives of a multi-objective run (one per fitness term).
MAX_OBJECTIVES = 16
#: A map from batches of JSON payloads to JSON results (see :mod:`.maps`).
BatchMap = Callable[[list[str]], list[str]]


class Fitness(base.Fitness):
    """The weighted-sum fitness: one score in (0, 1], maximised."""

    weights = (1.0,)


#: Fitness classes of 1..MAX_OBJECTIVES maximised objectives, made once at import
#: (DEAP checks that values and weights have one length).
FITNESS_OF: dict[int, type[base.Fitness]] = {
    n: type(f"Fitness{n}", (base.Fitness,), {"weights": (1.0,) * n, "__module__": __name__})
    for n in range(1, MAX_OBJECTIVES + 1)
}


class Individual(list):
    """A genome with a DEAP fitness and the record the service stores."""

    def __init__(self, genome: Sequence[float], record: dict[str, Any], objectives: int = 1):
        super().__init__(genome)
        self.fitness = FITNESS_OF[objectives]()
        self.record = record


#: The designer's guidance for the next generation: ``{"parents": [keys],
#: "ratings": {key: 0..1}}``; either may be empty.
Choice = Mapping[str, Any]

RunState = dict[str, Any]


def _objectives(spec: JobSpec) -> list[str]:
    return [t for t, w in sorted(spec.fitness.items()) if w > 0]


def _score_record(rec: dict[str, Any], spec: JobSpec) -> None:
    """Scores and fitness of a record from its costs (weights from the spec)."""
    scores = {t: T.score(rec["costs"].get(t, FAILED_COST)) for t in _objectives(spec)}
    total = sum(spec.fitness[t] for t in scores)
    rec["scores"] = scores
    rec["fitness"] = sum(spec.fitness[t] * s for t, s in scores.items()) / total


def _population_terms(records: list[dict[str, Any]], layout: Layout, spec: JobSpec) -> None:
    if "novelty" in spec.fitness:
        nov = T.novelty([r["genome"] for r in records], layout.low, layout.high)
        for r, v in zip(records, nov, strict=True):
            r["costs"]["novelty"] = T.novelty_cost(float(v))
    if "designer" in spec.fitness:
        for r in records:
            r["costs"]["designer"] = T.novelty_cost(r.get("rating", 0.5))
    for r in records:
        _score_record(r, spec)


def _individuals(records: Sequence[dict[str, Any]], spec: JobSpec) -> list[Individual]:
    out = []
    objectives = _objectives(spec)
    for r in records:
        ind = Individual(r["genome"], r, len(objectives) if spec.algorithm == "nsga2" else 1)
        if spec.algorithm == "nsga2":
            ind.fitness.values = tuple(r["scores"][t] for t in objectives)
        else:
            ind.fitness.values = (r["fitness"],)
        out.append(ind)
    return out


def _evaluate(records: list[dict[str, Any]], layout: Layout, spec: JobSpec,
              context: Mapping[str, Any], mapper: BatchMap, batches: int) -> None:
    """Fill ``costs`` and ``error`` of new records through the map, in order."""
    if not records:
        return
    terms = sorted(set(spec.fitness) - POPULATION_TERMS)
    size = max(1, math.ceil(len(records) / max(1, batches)))
    chunks = [records[i:i + size] for i in range(0, len(records), size)]
    payloads = [json.dumps({"kind": layout.kind, "terms": terms, "context": dict(context),
                            "docs": [r["doc"] for r in chunk]}, sort_keys=True)
                for chunk in chunks]
    # The map may draw from the global generators in this process (a Dask
    # scheduler in a LocalCluster picks workers with `random`): keep them out of the run.
    kept = random.getstate(), np.random.get_state()  # noqa: NPY002 - DEAP reads it
    answers = mapper(payloads)
    random.setstate(kept[0])
    np.random.set_state(kept[1])  # noqa: NPY002 - DEAP reads it
    for chunk, answer in zip(chunks, answers, strict=True):
        for r, res in zip(chunk, json.loads(answer), strict=True):
            r["costs"], r["error"] = res["costs"], res["error"]


def _record(key: str, genome: list[float], layout: Layout, generation: int,
            parents: Sequence[str], operator: str) -> dict[str, Any]:
    return {"key": key, "genome": genome, "doc": layout.decode(genome),
            "generation": generation, "parents": list(parents), "operator": operator}


def _log(state: RunState, spec: JobSpec, evaluated: int) -> None:
    fits = np.array([r["fitness"] for r in state["population"]])
    entry: dict[str, Any] = {"generation": state["generation"], "evaluations": evaluated,
                             "best": float(fits.max()), "mean": float(fits.mean()),
                             "std": float(fits.std()), "worst": float(fits.min()), "terms": {}}
    for t in _objectives(spec):
        v = np.array([r["scores"][t] for r in state["population"]])
        entry["terms"][t] = {"best": float(v.max()), "mean": float(v.mean())}
    # A list of plain records (DEAP's Logbook would turn the nested "terms" into chapters).
    state["logbook"].append(entry)


def _hall_of_fame(state: RunState, spec: JobSpec, new: Sequence[dict[str, Any]]) -> None:
    seen: dict[tuple[float, ...], dict[str, Any]] = {}
    for r in [*state["hall_of_fame"], *new]:
        seen.setdefault(tuple(r["genome"]), r)
    ranked = sorted(seen.values(), key=lambda r: (-r["fitness"], r["key"]))
    state["hall_of_fame"] = ranked[:spec.hall_of_fame]


def _pareto(state: RunState, spec: JobSpec) -> None:
    if spec.algorithm != "nsga2":
        return
    inds = _individuals(state["population"], spec)
    front = tools.sortNondominated(inds, len(inds), first_front_only=True)[0]
    state["pareto_front"] = sorted(ind.record["key"] for ind in front)


def _enter(state: RunState) -> None:
    version, internal, gauss = state["random_state"]
    random.setstate((version, tuple(internal), gauss))
    name, keys, pos, has_gauss, cached = state["numpy_global_state"]
    np.random.set_state((name, np.array(keys, dtype=np.uint32), pos, has_gauss, cached))  # noqa: NPY002 - DEAP reads it


def _leave(state: RunState) -> None:
    version, internal, gauss = random.getstate()
    state["random_state"] = [version, list(internal), gauss]
    name, keys, pos, has_gauss, cached = np.random.get_state()  # noqa: NPY002 - DEAP reads it
    state["numpy_global_state"] = [name, [int(k) for k in keys], int(pos), int(has_gauss),
                                   float(cached)]


def start(spec: JobSpec, layout: Layout, initial: Sequence[dict[str, Any]],
          mapper: BatchMap, *, context: Mapping[str, Any] | None = None,
          batches: int = 1) -> RunState:
    """Generation 0: the initial documents, then random ones up to μ, evaluated.

    ``initial`` documents are encoded into the layout (their shape must match);
    random genomes are drawn from a numpy Generator seeded with ``spec.seed``.
    """
    random.seed(spec.seed)
    np.random.seed(spec.seed)  # noqa: NPY002 - DEAP reads it
    rng = np.random.default_rng(spec.seed)
    t0 = time.perf_counter()
    records = []
    for i, doc in enumerate(initial[:spec.mu]):
        records.append(_record(f"g0-{i}", layout.encode(doc), layout, 0, (), "initial"))
    for i in range(len(records), spec.mu):
        records.append(_record(f"g0-{i}", layout.random(rng, spec.init.spread), layout, 0,
                               (), "random"))
    state: RunState = {"version": 1, "generation": 0, "population": records,
                       "hall_of_fame": [], "logbook": [], "evaluations": 0,
                       "context": dict(context or {}),
                       "timings": {"evaluation": 0.0, "variation": 0.0, "selection": 0.0}}
    _leave(state)
    t1 = time.perf_counter()
    _evaluate(records, layout, spec, state["context"], mapper, batches)
    t2 = time.perf_counter()
    _population_terms(records, layout, spec)
    state["evaluations"] = len(records)
    _hall_of_fame(state, spec, records)
    _pareto(state, spec)
    _log(state, spec, len(records))
    state["timings"]["evaluation"] += t2 - t1
    state["timings"]["variation"] += t1 - t0
    return state


def step(state: RunState, spec: JobSpec, layout: Layout, mapper: BatchMap, *,
         choice: Choice | None = None, batches: int = 1) -> RunState:
    """The next generation of ``state`` (a new document; ``state`` is not changed)."""
    state = json.loads(json.dumps(state))
    _enter(state)
    gen = state["generation"] + 1
    t0 = time.perf_counter()
    pop = state["population"]
    by_key = {r["key"]: r for r in pop}
    picked = _guided(by_key, choice)
    pool = picked or _selected_parents(pop, spec)
    children = vary([(r["key"], r["genome"]) for r in pool], spec.lambda_, layout,
                    spec.operators)
    offspring = [_record(f"g{gen}-{i}", c.genome, layout, gen, c.parents, c.operator)
                 for i, c in enumerate(children)]
    t1 = time.perf_counter()
    fresh = _not_reproduced(children, offspring, by_key, pool)
    _evaluate(fresh, layout, spec, state["context"], mapper, batches)
    t2 = time.perf_counter()
    everyone = (picked or pop) + offspring
    _population_terms(everyone, layout, spec)
    state["population"] = _survivors(everyone, spec)
    state["generation"] = gen
    state["evaluations"] += len(fresh)
    _hall_of_fame(state, spec, offspring)
    _pareto(state, spec)
    _log(state, spec, len(fresh))
    _leave(state)
    t3 = time.perf_counter()
    tm = state["timings"]
    tm["variation"] += t1 - t0
    tm["evaluation"] += t2 - t1
    tm["selection"] += t3 - t2
    state["offspring"] = [r["key"] for r in offspring]
    return state


def _guided(by_key: dict[str, dict[str, Any]], choice: Choice | None) -> list[dict[str, Any]]:
    """The designer's ``choice`` applied: its ratings recorded on the population (each
    clamped to [1e-6, 1]), and the records of the parents it picks (unknown keys left out)."""
    picked = [by_key[k] for k in (choice or {}).get("parents", []) if k in by_key]
    for key, rating in (choice or {}).get("ratings", {}).items():
        if key in by_key:
            by_key[key]["rating"] = float(min(max(rating, 1e-6), 1.0))
    return picked


def _selected_parents(pop: list[dict[str, Any]], spec: JobSpec) -> list[dict[str, Any]]:
    """The parents when the designer picks none: the whole population for NSGA-II,
    else DEAP's tournament."""
    if spec.algorithm == "nsga2":
        return pop
    return [ind.record for ind in tools.selTournament(
        _individuals(pop, spec), len(pop), tournsize=spec.operators.tournament)]


def _not_reproduced(children: Sequence[Child], offspring: list[dict[str, Any]],
                    by_key: dict[str, dict[str, Any]], pool: list[dict[str, Any]]
                    ) -> list[dict[str, Any]]:
    """The offspring to evaluate. Reproduced children are copies: they keep their
    parent's costs, as DEAP keeps a valid fitness, and only the others are evaluated."""
    fresh = []
    for child, rec in zip(children, offspring, strict=True):
        if child.operator == "reproduction":
            parent = by_key.get(child.parents[0]) or next(
                r for r in pool if r["key"] == child.parents[0])
            rec["costs"], rec["error"] = dict(parent["costs"]), parent.get("error")
        else:
            fresh.append(rec)
    return fresh


def _survivors(everyone: list[dict[str, Any]], spec: JobSpec) -> list[dict[str, Any]]:
    """The μ records kept: DEAP's ``selNSGA2`` for several objectives, else ``selBest``."""
    inds = _individuals(everyone, spec)
    if spec.algorithm == "nsga2":
        survivors = tools.selNSGA2(inds, spec.mu)
    else:
        survivors = tools.selBest(inds, min(spec.mu, len(inds)))
    return [ind.record for ind in survivors]


def run(spec: JobSpec, layout: Layout, initial: Sequence[dict[str, Any]], mapper: BatchMap,
        *, context: Mapping[str, Any] | None = None, batches: int = 1,
        state: RunState | None = None) -> Iterator[RunState]:
    """Every generation's state in turn, from ``state`` (a checkpoint) or a new start."""
    if state is None:
        state = start(spec, layout, initial, mapper, context=context, batches=batches)
        yield state
    while state["generation"] < spec.generations:
        state = step(state, spec, layout, mapper, batches=batches)
        yield state


def result(state: RunState) -> dict[str, Any]:
    """The deterministic part of a finished run: what two runs with one seed share."""
    keep = ("key", "genome", "doc", "fitness", "scores", "costs", "parents", "operator",
            "generation", "error")
    strip = lambda rs: [{k: r.get(k) for k in keep} for r in rs]  # noqa: E731
    logbook = [{k: v for k, v in e.items()} for e in state["logbook"]]
    return {"generation": state["generation"], "evaluations": state["evaluations"],
            "population": strip(state["population"]),
            "hall_of_fame": strip(state["hall_of_fame"]),
            "pareto_front": state.get("pareto_front"), "logbook": logbook}
