"""constraints.txt pins what the project installs, and the test command installs with it."""

from __future__ import annotations

import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from tests.service.test_readme import quick_start_lines

ROOT = Path(__file__).resolve().parent.parent


def _pins() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"constraints.txt: {line!r} is not a pin (name==version)"
            pins[canonicalize_name(name)] = version
    return pins


def test_every_dependency_and_test_tool_is_pinned_within_its_range():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    pins = _pins()
    extras = project["optional-dependencies"]
    own = canonicalize_name(project["name"])
    for spec in [*project["dependencies"], *(s for e in ("test", "dask") for s in extras[e])]:
        req = Requirement(spec)
        name = canonicalize_name(req.name)
        if name == own:  # an extra that pulls in another (test → [dask]) is no pin
            continue
        assert name in pins, f"{req.name} is not in constraints.txt"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"constraints.txt pins {req.name}=={pins[name]}, outside {req.specifier}")


def test_the_test_command_installs_with_the_pins():
    assert "-c constraints.txt" in quick_start_lines()[1]
