"""Shared pytest options."""

from __future__ import annotations


def pytest_addoption(parser):
    parser.addoption(
        "--store-golden",
        action="store_true",
        default=False,
        help="re-record the golden reference pictures in tests/golden/references/",
    )


def pytest_configure(config):
    from tests.golden import compare

    compare.set_store(config.getoption("--store-golden"))
