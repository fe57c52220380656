"""Benchmark: evaluations per second of an evolution job, three ways, in one run.

A 100-individual, 50-generation run on an 8 × 8 design (weighted sum of
single cord, curvature and grid fit) evaluated serially, on a local process
pool, and on a Dask ``LocalCluster`` with as many worker processes. Prints
evaluations per second of each and their ratios to serial (ratios measured in
one process stay meaningful on a shared, noisy machine; absolute rates do not),
checks the three results are identical, and — from a profile of the serial
run — the share of time spent in DEAP's code against our fitness code.

    python bench/evolution.py [--population 100] [--generations 50] [--workers N]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import time

from engine.evolution.layouts import layout_for
from engine.evolution.loop import result, run
from engine.evolution.maps import DASK_MISSING, DaskMap, PoolMap, SerialMap, dask_installed
from schemas.evolution import JobSpec


def spec(population: int, generations: int) -> JobSpec:
    return JobSpec.model_validate({
        "kind": "designs", "population": population, "generations": generations, "seed": 1,
        "init": {"grid": {"width": 8, "height": 8}},
        "fitness": {"single_cord": 1.0, "curvature": 1.0, "grid_fit": 1.0}})


def timed(job: JobSpec, mapper, batches: int) -> tuple[float, int, str, dict]:
    layout = layout_for("design", job.init, None)  # the spec's kind, by the engine's name
    t0 = time.perf_counter()
    *_, last = run(job, layout, [], mapper, batches=batches)
    dt = time.perf_counter() - t0
    return dt, last["evaluations"], json.dumps(result(last), sort_keys=True), last["timings"]


def shares(job: JobSpec) -> dict[str, float]:
    """Shares of a profiled serial run: DEAP's own code (operators and selection;
    it calls little but ``random``), our fitness code (``evaluate_batch`` with
    everything it calls: geometry, terms, numpy, shapely), and the rest of the
    loop (decoding genomes, bookkeeping)."""
    prof = cProfile.Profile()
    prof.enable()
    timed(job, SerialMap(), 1)
    prof.disable()
    stats = pstats.Stats(prof).stats  # type: ignore[attr-defined]
    total = sum(tt for (_cc, _nc, tt, _ct, _callers) in stats.values())
    deap = sum(tt for (path, _l, _f), (_cc, _nc, tt, _ct, _c) in stats.items()
               if f"{os.sep}deap{os.sep}" in path)
    fitness = sum(ct for (path, _l, fn), (_cc, _nc, _tt, ct, _c) in stats.items()
                  if fn == "evaluate_batch" and path.endswith("evaluate.py"))
    return {"deap": deap / total, "fitness code": fitness / total,
            "rest of the loop": max(0.0, 1.0 - (deap + fitness) / total)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=100)
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--profile-generations", type=int, default=5,
                    help="generations of the profiled serial run (profiling is slow)")
    args = ap.parse_args()
    job = spec(args.population, args.generations)
    batches = 4 * args.workers
    print(f"{args.population} individuals × {args.generations} generations, 8 × 8 design, "
          f"{args.workers} workers")

    rows = []
    dt, n, serial, tm = timed(job, SerialMap(), 1)
    rows.append(("serial", dt, n, serial))
    print(f"  serial: evaluation {tm['evaluation']:.2f} s, variation {tm['variation']:.2f} s, "
          f"selection {tm['selection']:.2f} s")
    with PoolMap(args.workers) as pool:
        rows.append(("process pool", *timed(job, pool, batches)[:3]))
    if dask_installed():
        from distributed import Client, LocalCluster

        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=40) as cluster, \
                Client(cluster) as client:
            rows.append(("dask LocalCluster", *timed(job, DaskMap(client=client), batches)[:3]))
    else:
        print(f"  no Dask row: {DASK_MISSING}")

    base = rows[0][2] / rows[0][1]
    for name, dt, n, res in rows:
        rate = n / dt
        same = "same result" if res == serial else "RESULT DIFFERS"
        print(f"{name:>18}: {n} evaluations in {dt:7.2f} s = {rate:7.1f} /s "
              f"({rate / base:4.2f}× serial, {same})")

    small = spec(args.population, args.profile_generations)
    s = shares(small)
    print(f"profile of a serial run ({args.profile_generations} generations): "
          + ", ".join(f"{k} {100 * v:.1f} %" for k, v in s.items()))


if __name__ == "__main__":
    main()
