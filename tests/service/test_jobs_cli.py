"""``celtic evolve``: a job without the server; bad specs end with one line and exit 2."""

from __future__ import annotations

import json
from pathlib import Path

from tests.service.conftest import celtic
from tests.service.jobs_support import canonical, engine_result

SPEC = {"kind": "designs", "population": 6, "generations": 2, "seed": 3, "hall_of_fame": 3,
        "init": {"grid": {"width": 3, "height": 3}}, "fitness": {"grid_fit": 1.0}}


def test_evolve_writes_the_result_and_the_hall_of_fame(tmp_path: Path) -> None:
    (tmp_path / "spec.json").write_text(json.dumps(SPEC))
    run = celtic("evolve", "spec.json", "--out", "out", "--map", "serial", "--quiet",
                  cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    expected = engine_result(SPEC)
    assert result["hall_of_fame"] == expected["hall_of_fame"]
    assert result["logbook"] == expected["logbook"] and len(result["logbook"]) == 3
    for i, rec in enumerate(expected["hall_of_fame"]):
        hof = json.loads((tmp_path / "out" / f"hof-{i:02d}.json").read_text())
        assert canonical("designs", hof["genotype"]) == canonical("designs", rec["doc"])
        assert hof["fitness"] == rec["fitness"]
        assert (tmp_path / "out" / f"hof-{i:02d}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_specs_end_with_one_line_and_exit_2(tmp_path: Path) -> None:
    cases = {
        "small.json": ({**SPEC, "population": 1}, "population"),
        "terms.json": ({**SPEC, "fitness": {"beauty": 1}}, "fitness"),
        "big.json": ({**SPEC, "population": 500, "generations": 1000,
                      "init": {"grid": {"width": 20, "height": 20}}}, "population"),
        "ids.json": ({**SPEC, "initial": ["00000000-0000-4000-8000-000000000009"]}, "initial"),
    }
    for name, (spec, field) in cases.items():
        (tmp_path / name).write_text(json.dumps(spec))
        run = celtic("evolve", name, "--map", "serial", cwd=tmp_path)
        assert run.returncode == 2, (name, run.stderr)
        assert run.stderr.count("\n") == 1 and field in run.stderr, run.stderr
    (tmp_path / "nojson.json").write_text("{")
    assert celtic("evolve", "nojson.json", cwd=tmp_path).returncode == 2
    assert celtic("evolve", "missing.json", cwd=tmp_path).returncode == 2
