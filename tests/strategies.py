"""Hypothesis strategies shared by the test suite: grids and break layouts."""

from __future__ import annotations

from hypothesis import strategies as st

from engine.grid import Grid


def internal_sites(p: int, q: int) -> list[tuple[int, int]]:
    """Every internal site of a p × q grid, in (X, Y) order."""
    return [(x, y) for x in range(1, 2 * p) for y in range(1, 2 * q) if (x + y) % 2 == 1]


@st.composite
def grids(draw, max_size: int = 8, min_size: int = 1, mirror_kinds: bool = True) -> Grid:
    """A random grid with a random subset of internal sites broken.

    With ``mirror_kinds`` some breaks get an explicit (possibly non-default)
    mirror kind; otherwise every break lies along its edge.
    """
    p = draw(st.integers(min_size, max_size))
    q = draw(st.integers(min_size, max_size))
    sites = internal_sites(p, q)
    chosen = []
    if sites:
        chosen = draw(st.lists(st.sampled_from(sites), unique=True, max_size=len(sites)))
    breaks = []
    for x, y in chosen:
        if mirror_kinds and draw(st.booleans()):
            breaks.append((x, y, draw(st.sampled_from("hv"))))
        else:
            breaks.append((x, y))
    return Grid.with_breaks(p, q, breaks)
