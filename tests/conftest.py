"""Shared pytest options: ``--store-golden``, and ``--run-long`` for the tests marked
``long`` (minutes each, e.g. the full fuzz run), which are deselected without it."""

from __future__ import annotations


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

    compare.set_store(config.getoption("--store-golden"))


def pytest_collection_modifyitems(config, items):
    # `long` is not `slow`: slow tests (seconds) run in the normal suite; long ones
    # (minutes) only when asked for, so that the suite stays within CI's time.
    if config.getoption("--run-long"):
        return
    long = [item for item in items if item.get_closest_marker("long")]
    if long:
        config.hook.pytest_deselected(items=long)
        items[:] = [item for item in items if not item.get_closest_marker("long")]
