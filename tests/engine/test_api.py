"""The engine's public API (engine/__init__.py): its examples run, every name resolves."""

from __future__ import annotations

import doctest
import subprocess
import sys

import engine


def test_the_examples_in_the_api_docstring_run():
    result = doctest.testmod(engine, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 10 and result.failed == 0


def test_every_public_name_resolves_to_its_module_s_own():
    import importlib

    assert sorted(engine.__all__) == sorted(engine._MODULE_OF)
    for name in engine.__all__:
        value = getattr(engine, name)
        module = importlib.import_module(engine._MODULE_OF[name])
        assert value is getattr(module, name), name


def test_importing_the_engine_loads_none_of_it():
    # The server imports engine.errors; the package itself must not pull in the rest.
    code = ("import sys, engine, engine.errors; "
            "print(sorted(m for m in sys.modules if m.startswith('engine')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "['engine', 'engine.errors']"
