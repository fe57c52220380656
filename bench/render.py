"""Benchmark: the renderer's stages, and the direct PNG against cairosvg.

Designs: the 12 × 12 panel (``examples/panel-12x12.json``, many breaks, so many
crossings beside bends) and plain 50 × 50 and 100 × 100 grids (9 800 and 39 600
crossings, almost all between straight diagonals: the renderer's scale). Per
design it prints milliseconds for each stage — geometry (trace, crossings,
smooth cords), scene (inflation, gaps, thinning), writing the SVG text — and per
PNG size:

* ``cairosvg``: rasterising our own SVG document with cairosvg, the old path;
* ``paint``: painting the scene straight onto cairo (``engine.render.raster``);
* ``png``: what a design's PNG costs after geometry (``render_design_png`` on a
  built knot): scene + paint, or at ≤ 12 pixels per cell the coarse painter;
* the ratios ``paint / cairosvg`` and ``png / cairosvg`` (goal: ≤ 0.5).

The timings of one design are interleaved (each repeat runs every path once),
so the ratios compare runs in the same process under the same load, which stay
meaningful on a shared, noisy machine where absolute times do not.

    python bench/render.py [--repeat 5] [--big]   # --big: 100 × 100 too
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from engine.knotwork import _render_style, build, render_design_png, render_design_svg
from engine.render import design_scene, render_png, scene_png, scene_svg
from schemas.design import DesignGenotype

PANEL = Path(__file__).resolve().parents[1] / "examples" / "panel-12x12.json"


def interleaved(repeat: int, stages: dict[str, Callable[[], Any]]) -> dict[str, float]:
    """Best time of each stage over ``repeat`` rounds, each round running every stage."""
    best = dict.fromkeys(stages, float("inf"))
    for _ in range(repeat):
        for name, fn in stages.items():
            t0 = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - t0)
    return best


def run(title: str, design: DesignGenotype, repeat: int, sizes: tuple[int, ...]) -> None:
    render_design_svg(design)  # warm the segment caches, as a running service has them
    knot = build(design)
    _ = knot.curves
    bounds = (0.0, 0.0, float(design.grid.width), float(design.grid.height))
    style = _render_style(design)
    inputs = knot.render_inputs()
    scene = design_scene(inputs, style, bounds)
    svg = scene_svg(scene)

    def geometry():
        _ = build(design).curves

    t = interleaved(repeat, {
        "geometry": geometry,
        "scene": lambda: design_scene(inputs, style, bounds),
        "svg text": lambda: scene_svg(scene),
    })
    print(f"{title}: {knot.trace.crossing_count} crossings, {len(knot.trace.cords)} cords, "
          f"SVG {len(svg) / 1024:.0f} KiB")
    print("  " + "  ".join(f"{k} {1000 * v:.1f} ms" for k, v in t.items()))
    print(f"  {'PNG':>6} {'cairosvg':>9} {'paint':>8} {'png':>8} {'paint/cairosvg':>15} "
          f"{'png/cairosvg':>13}")
    for size in sizes:
        p = interleaved(repeat, {
            "cairosvg": lambda s=size: render_png(svg, s),
            "paint": lambda s=size: scene_png(scene, s),
            # What the service pays after geometry: the scene painted, or at a few
            # pixels per cell the coarse painter (engine/render/coarse.py).
            "png": lambda s=size: render_design_png(design, s, knot),
        })
        print(f"  {size:>6} {1000 * p['cairosvg']:8.1f}ms {1000 * p['paint']:6.1f}ms "
              f"{1000 * p['png']:6.1f}ms {p['paint'] / p['cairosvg']:15.2f} "
              f"{p['png'] / p['cairosvg']:13.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--big", action="store_true", help="also the 100 × 100 grid")
    args = parser.parse_args()
    panel = DesignGenotype.model_validate(json.loads(PANEL.read_text()))
    run(f"12 × 12 panel ({PANEL.name})", panel, args.repeat, (256, 1024))
    for n in (50, 100) if args.big else (50,):
        plain = DesignGenotype.model_validate({"grid": {"width": n, "height": n}})
        # The big grids take seconds per image: fewer repeats.
        run(f"{n} × {n} plain grid", plain, max(1, min(args.repeat, 2)), (256, 1024))


if __name__ == "__main__":
    main()
