"""``celtic evolve``: a job without the server; bad specs end with one line and exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from service.cli.main import main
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


def test_bad_specs_end_with_one_line_and_exit_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    cases = {
        "small.json": ({**SPEC, "population": 1}, "population"),
        "terms.json": ({**SPEC, "fitness": {"beauty": 1}}, "fitness"),
        "big.json": ({**SPEC, "population": 500, "generations": 1000,
                      "init": {"grid": {"width": 20, "height": 20}}}, "population"),
        "ids.json": ({**SPEC, "initial": ["00000000-0000-4000-8000-000000000009"]}, "initial"),
    }
    for name, (spec, _) in cases.items():
        (tmp_path / name).write_text(json.dumps(spec))
    (tmp_path / "nojson.json").write_text("{")
    # The real command for one case; the others through the same main() in process
    # (each process would spend ~3 CPU s importing the evolution engine to refuse).
    run = celtic("evolve", "small.json", "--map", "serial", cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    assert run.stderr.count("\n") == 1 and "population" in run.stderr, run.stderr
    monkeypatch.chdir(tmp_path)
    for name, (_, field) in cases.items():
        assert main(["evolve", name, "--map", "serial"]) == 2, name
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and field in err, err
    assert main(["evolve", "nojson.json"]) == 2
    assert main(["evolve", "missing.json"]) == 2
