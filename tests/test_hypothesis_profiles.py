"""The hypothesis profiles of tests/conftest.py reach every property test."""

from __future__ import annotations

import ast
from pathlib import Path

from hypothesis import settings

from tests.strategies import examples

TESTS = Path(__file__).resolve().parent


def test_no_test_fixes_its_own_example_count():
    # In a test's @settings(...), a number would stay the same under
    # HYPOTHESIS_PROFILE=thorough; examples(share) scales with the profile.
    fixed = [
        f"{path.relative_to(TESTS)}:{node.lineno}"
        for path in TESTS.rglob("*.py")
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
        if isinstance(node, ast.Call) and ast.unparse(node.func).endswith("settings")
        for kw in node.keywords
        if kw.arg == "max_examples" and not ast.unparse(kw.value).startswith("examples(")
    ]
    assert len(list(TESTS.rglob("test_*.py"))) > 50  # the walk found the tests
    assert fixed == []


def test_thorough_searches_every_test_ten_times_as_long():
    loaded = settings.get_current_profile_name()
    counts = {}
    try:
        for name in ("default", "thorough"):
            settings.load_profile(name)
            counts[name] = settings.default.max_examples, examples(0.3)
            assert settings.default.deadline is None, name  # busy machines are not slow code
    finally:
        settings.load_profile(loaded)
    assert counts["thorough"] == tuple(10 * n for n in counts["default"])
