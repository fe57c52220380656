"""Benchmark: render knots to SVG and to PNG at 256 and 1024 px.

Two designs: the 12 × 12 panel (``examples/panel-12x12.json``, many breaks,
so many crossings beside bends) and a 100 × 100 plain grid (19 800 crossings,
almost all between straight diagonals: the renderer's scale). Prints
milliseconds per image and the share of each stage: geometry (trace, crossings,
smooth cords), SVG writing (inflation, gaps, document) and rasterisation
(cairosvg). Shares are ratios measured in the same process, which stay
meaningful on a shared, noisy machine where absolute times do not.

    python bench/render.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from engine.knotwork import build, render_design_svg
from engine.render import render_png
from schemas.design import DesignGenotype

PANEL = Path(__file__).resolve().parents[1] / "examples" / "panel-12x12.json"
PLAIN = {"grid": {"width": 100, "height": 100}}


def best_of(repeat: int, fn):
    best, value = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value


def run(title: str, design: DesignGenotype, repeat: int, sizes: tuple[int, ...]) -> None:
    render_design_svg(design)  # warm the segment caches, as a running service has them

    def geometry():
        knot = build(design)
        _ = knot.curves
        return knot

    t_geom, knot = best_of(repeat, geometry)
    t_svg, svg = best_of(repeat, lambda: render_design_svg(design, knot))
    print(f"{title}: {knot.trace.crossing_count} crossings, "
          f"{len(knot.trace.cords)} cords, SVG {len(svg) / 1024:.0f} KiB")
    print(f"{'output':>10} {'ms/image':>9} {'geometry':>9} {'svg':>6} {'raster':>7}")
    total_svg = t_geom + t_svg
    print(f"{'SVG':>10} {1000 * total_svg:9.1f} {t_geom / total_svg:9.0%} "
          f"{t_svg / total_svg:6.0%} {0:7.0%}")
    for size in sizes:
        t_png, _ = best_of(repeat, lambda s=size: render_png(svg, s))
        total = total_svg + t_png
        print(f"{f'PNG {size}':>10} {1000 * total:9.1f} {t_geom / total:9.0%} "
              f"{t_svg / total:6.0%} {t_png / total:7.0%}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    panel = DesignGenotype.model_validate(json.loads(PANEL.read_text()))
    run(f"12 × 12 panel ({PANEL.name})", panel, args.repeat, (256, 1024))
    plain = DesignGenotype.model_validate(PLAIN)
    # The big grid takes seconds per image: fewer repeats.
    run("100 × 100 plain grid", plain, max(1, min(args.repeat, 2)), (1024,))


if __name__ == "__main__":
    main()
