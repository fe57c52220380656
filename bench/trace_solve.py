"""Benchmark: trace + solve on 100², 300² and 1000² plain grids, and breaks against none.

Beside the vectorised tracer and solver, the literal pure-Python particle walk
(engine.reference_tracer) runs on the same grids in the same process, so the
ratio is meaningful on a shared, noisy machine. The naive walk is skipped on the
largest grid unless --naive-all is given (it takes a minute or more there).

Then a 300² grid with 10 % of its internal sites broken (seeded) against the plain
300², interleaved: building the ``Grid`` and tracing it, as a ratio to the plain
grid's (goal ≤ 1.5), and the literal walk against the vectorised trace (goal ≥ 50).

    python bench/trace_solve.py [--repeat 3] [--naive-all]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from engine.grid import Grid
from engine.grid_crossings import solve_grid
from engine.reference_tracer import trace_naive
from engine.tracer import trace


def best_of(repeat: int, fn) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--naive-all", action="store_true")
    args = parser.parse_args()
    print(f"{'grid':>10} {'crossings':>10} {'trace s':>9} {'solve s':>9} {'total s':>9} "
          f"{'naive s':>9} {'ratio':>7}")
    for n in (100, 300, 1000):
        grid = Grid(n, n)
        t_trace = best_of(args.repeat, lambda g=grid: trace(g))
        traced = trace(grid)
        t_solve = best_of(args.repeat, lambda t=traced: solve_grid(t))
        total = t_trace + t_solve
        if n < 1000 or args.naive_all:
            t_naive = best_of(1, lambda g=grid: trace_naive(g))
            naive, ratio = f"{t_naive:9.3f}", f"{t_naive / t_trace:6.0f}×"
        else:
            naive, ratio = f"{'—':>9}", f"{'—':>7}"
        print(f"{n:>4} × {n:<4}{traced.crossing_count:>10} {t_trace:9.3f} {t_solve:9.3f} "
              f"{total:9.3f} {naive} {ratio}")
    print("ratio = naive walk (trace only) / vectorised trace, same grid, same process")
    breaks_against_plain(args.repeat)


def breaks_against_plain(repeat: int, n: int = 300, share: float = 0.1) -> None:
    rng = np.random.default_rng(1)
    sites = [(x, y) for x in range(1, 2 * n) for y in range(1, 2 * n) if (x + y) % 2 == 1]
    chosen = rng.choice(len(sites), int(share * len(sites)), replace=False)
    breaks = [sites[i] for i in chosen.tolist()]
    as_array = np.array(breaks, dtype=np.int64)
    builds = {
        "plain": lambda: Grid(n, n),
        "breaks (array)": lambda: Grid.from_arrays(n, n, as_array),
        "breaks (tuples)": lambda: Grid.with_breaks(n, n, breaks),
    }
    best = dict.fromkeys(builds, float("inf"))
    for _ in range(max(repeat, 5)):  # interleaved: all see the same machine
        for name, build in builds.items():
            t0 = time.perf_counter()
            trace(build())
            best[name] = min(best[name], time.perf_counter() - t0)
    grid = Grid.from_arrays(n, n, as_array)
    t_naive = best_of(1, lambda: trace_naive(grid))
    t_trace = best_of(max(repeat, 5), lambda: trace(grid))
    print(f"{n} × {n}, {share:.0%} breaks ({len(breaks)}), grid + trace, best of interleaved runs:")
    for name, t in best.items():
        print(f"  {name:16} {t * 1000:7.1f} ms  {t / best['plain']:5.2f}× plain")
    print(f"  goal: breaks ≤ 1.5× plain; naive walk / trace {t_naive / t_trace:.0f}× (goal ≥ 50)")


if __name__ == "__main__":
    main()
