"""Shared pytest options and the hypothesis profiles.

Options: ``--store-golden``, and ``--run-long`` for the tests marked ``long``
(minutes each, e.g. the full fuzz run), which are deselected without it.

Profiles (``HYPOTHESIS_PROFILE``): ``default`` — what every run uses unless told
otherwise, derandomized: the same examples on every run, so a verdict (CI's) never
depends on the draw; ``thorough`` — ten times the examples, drawn at random, for a
search before a release or after touching the tracer, solver, renderer or importer
(what it finds becomes a test of its own). Neither has a deadline: the suite runs
in parallel (pytest-xdist) on machines that are busy with other work, where a
200 ms deadline fails a correct example because the machine was slow. A test whose
examples are expensive asks for a share of the profile's count
(``max_examples=examples(0.3)``, :func:`tests.strategies.examples`), never a number,
so ``thorough`` searches it ten times as long too (tests/test_hypothesis_profiles.py).
"""

from __future__ import annotations

import os
from collections import Counter

from hypothesis import settings

settings.register_profile("default", deadline=None, derandomize=True)
settings.register_profile("thorough", deadline=None, max_examples=1000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


def pytest_addoption(parser):
    parser.addoption(
        "--store-golden",
        action="store_true",
        default=False,
        help="re-record the golden reference pictures in tests/golden/references/",
    )
    parser.addoption(
        "--run-long",
        action="store_true",
        default=False,
        help="also run the tests marked long (minutes each: the full fuzz run)",
    )


def pytest_configure(config):
    from tests.golden import compare

    # Runs in every xdist worker too (each gets the command line's options), so
    # --store-golden records from whichever worker draws a picture.
    compare.set_store(config.getoption("--store-golden"))


def pytest_collection_modifyitems(config, items):
    # `long` is not `slow`: slow tests (seconds) run in the normal suite; long ones
    # (minutes) only when asked for, so that the suite stays within CI's time.
    if not config.getoption("--run-long"):
        long = [item for item in items if item.get_closest_marker("long")]
        if long:
            config.hook.pytest_deselected(items=long)
            items[:] = [item for item in items if not item.get_closest_marker("long")]
    # Longest files first: xdist hands out whole files in this order (--dist loadfile
    # with --no-loadscope-reorder), and a long file handed out last keeps one core
    # busy while the other waits at the end. A file's length is the seconds its slow
    # tests declare (``@pytest.mark.slow(seconds=45)``; 5 when they do not say), then
    # its number of tests. A stable sort: every worker collects the same order, as
    # xdist requires.
    seconds: Counter = Counter()
    for item in items:
        mark = item.get_closest_marker("slow")
        if mark is not None:
            seconds[item.path] += mark.kwargs.get("seconds", 5)
    per_file = Counter(item.path for item in items)
    items.sort(key=lambda item: (-seconds[item.path], -per_file[item.path]))
