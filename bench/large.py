"""Benchmark: big designs to PNG at 1024 px, in process, and the cost exponent.

Plain n × n grids (2n² − 2n crossings) rendered with ``render_design_png`` at 1024
px for n = 50, 100, 200 — the service's own maximum is 200 × 200. At 1024 px a
200 × 200 grid has 5 pixels per cell and a 100 × 100 one 10: their PNGs are
stroked from the centre lines (engine/render/coarse.py, up to 12 pixels per
cell); a 50 × 50 one (20) is painted from the run polygons. Printed: best wall
time of ``--repeat`` runs, peak memory of the render (tracemalloc, in a separate
run), and the exponent of time against crossings from 50² to 200² (goal ≤ 1.05;
a 200² design < 3 s).

Then the coarse painter alone at a fixed 5 pixels per cell (sizes 255, 505,
1005), whose cost exponent is its own scaling.

    python bench/large.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import math
import time
import tracemalloc

from engine.knotwork import render_design_png
from schemas.design import DesignGenotype


def best(repeat: int, fn) -> float:
    out = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t0)
    return out


def peak_mb(fn) -> float:
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def exponent(rows: list[tuple[int, float]]) -> float:
    (n0, t0), (n1, t1) = rows[0], rows[-1]
    c0, c1 = 2 * n0 * n0 - 2 * n0, 2 * n1 * n1 - 2 * n1
    return math.log(t1 / t0) / math.log(c1 / c0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    render_design_png(DesignGenotype.model_validate({"grid": {"width": 4, "height": 4}}), 64)
    for title, sizes in (("1024 px", {50: 1024, 100: 1024, 200: 1024}),
                         ("5 px per cell (coarse painter)", {50: 255, 100: 505, 200: 1005})):
        print(f"{title}:")
        rows = []
        for n, size in sizes.items():
            design = DesignGenotype.model_validate({"grid": {"width": n, "height": n}})
            t = best(args.repeat, lambda d=design, s=size: render_design_png(d, s))
            mb = peak_mb(lambda d=design, s=size: render_design_png(d, s))
            rows.append((n, t))
            print(f"  {n:>3} × {n:<3} {2 * n * n - 2 * n:>6} crossings  {size:>4} px  "
                  f"{t:6.2f} s  peak {mb:6.0f} MB")
        print(f"  cost exponent 50² → 200²: {exponent(rows):.2f}")


if __name__ == "__main__":
    main()
