"""The celtic command line, run as a real subprocess — and, where a table of cases
only varies the arguments, as ``service.cli.main(argv)`` in the test's own process:
the same code (the console script is ``raise SystemExit(main())``) without an
interpreter start and the engine's imports for each case (~1.5 CPU s apiece)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from engine.knotwork import build
from engine.pd import pd_array
from schemas.design import DesignGenotype
from service.cli.main import main
from tests.service.conftest import celtic

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_info_json_reports_the_knot() -> None:
    run = celtic("info", "--grid", "2x3", "--json")
    assert run.returncode == 0, run.stderr
    info = json.loads(run.stdout)
    assert info["width"] == 2 and info["height"] == 3
    assert info["cords"] == 1 and info["crossings"] == 7 and info["free_loops"] == 0
    assert info["open"] == 0 and info["lengths"] == [24]
    assert len(info["pd"]) == 7 and all(len(x) == 4 for x in info["pd"])


def test_the_command_line_takes_grids_past_the_services_limit() -> None:
    # The engine's limit (2000), not the service's (200): a p × q plain grid has
    # 2pq − p − q crossings and gcd(p, q) cords.
    run = celtic("info", "--grid", "400x300", "--json")
    assert run.returncode == 0, run.stderr
    info = json.loads(run.stdout)
    assert info["crossings"] == 2 * 400 * 300 - 400 - 300 == len(info["pd"])
    assert info["cords"] == 100
    # The PD code is written a slice of rows at a time: the slices join into the
    # engine's own array, row for row.
    knot = build(DesignGenotype.model_validate({"grid": {"width": 400, "height": 300}}))
    assert info["pd"] == pd_array(knot.trace, knot.solution).tolist()
    too_big = celtic("info", "--grid", "2001x2", "--json")
    assert too_big.returncode == 2 and "2000" in too_big.stderr


def test_info_with_breaks_and_no_pd() -> None:
    run = celtic("info", "--grid", "2x1", "--break", "2,1", "--json", "--no-pd")
    info = json.loads(run.stdout)
    assert info["cords"] == 2 and info["free_loops"] == 2 and info["crossings"] == 0
    assert info["pd"] == []


def test_options_extend_a_design_file(tmp_path: Path) -> None:
    design = tmp_path / "d.json"
    design.write_text(json.dumps({"grid": {"width": 3, "height": 3, "breaks": [{"at": [3, 2]}]}}))
    info = json.loads(celtic("info", str(design), "--break", "2,3", "--json").stdout)
    assert info["breaks"] == 2 and info["crossings"] == 12 - 2


def test_design_from_stdin() -> None:
    run = celtic("info", "-", "--json", stdin=json.dumps({"grid": {"width": 4, "height": 4}}))
    assert json.loads(run.stdout)["cords"] == 4


def test_flip_changes_the_pd_code_not_the_counts() -> None:
    a = json.loads(celtic("info", "--grid", "3x2", "--json").stdout)
    b = json.loads(celtic("info", "--grid", "3x2", "--flip", "--json").stdout)
    assert a["crossings"] == b["crossings"] and a["pd"] != b["pd"]


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["info"], "give a DESIGN.json or --grid"),
        (["info", "--grid", "0x3"], "/grid/width: "),
        (["info", "--grid", "axb"], "--grid wants PxQ"),
        (["info", "--grid", "3x3", "--break", "2,2"], "not a site"),
        (["info", "--grid", "3x3", "--break", "3,2,q"], "mirror"),
        (["info", "--grid", "3x3", "--break", "0,1"], "on the border"),
        (["info", "/no/such/design.json"], "cannot read /no/such/design.json"),
        (["render", "--grid", "2x2", "-o", "out.gif"], "-o wants a name ending in .svg or .png"),
        (["render", "--grid", "2x2", "-o", "out.png", "--size", "5000"], "--size must be"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_is_one_line_and_status_2(args: list[str], expected: str, tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2  # an exception instead (a traceback) fails the test
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert expected in lines[0] and not out


def test_bad_input_from_the_real_command_is_one_line_and_status_2(tmp_path: Path) -> None:
    # The table above, through the console script's process for two of its cases.
    for args, expected in ((["info", "--grid", "0x3"], "/grid/width"),
                           (["frobnicate"], "invalid choice")):
        run = celtic(*args, cwd=tmp_path)
        assert run.returncode == 2
        lines = run.stderr.strip().splitlines()
        assert len(lines) == 1, run.stderr
        assert expected in lines[0]
        assert "Traceback" not in run.stderr


def test_bad_json_file_is_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    run = celtic("info", str(bad))
    assert run.returncode == 2 and "is not JSON" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1


def test_render_svg_and_png(tmp_path: Path) -> None:
    svg = tmp_path / "k.svg"
    png = tmp_path / "k.png"
    assert celtic("render", "--grid", "3x2", "-o", str(svg)).returncode == 0
    assert svg.read_text().lstrip().startswith("<")
    run = celtic("render", "--grid", "3x2", "--break", "3,2", "-o", str(png), "--size", "300")
    assert run.returncode == 0, run.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(data[16:20], "big") == 300  # IHDR width


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.json")))
def test_examples_render(name: str, tmp_path: Path) -> None:
    # In process (test_render_svg_and_png runs the real command): every example renders.
    assert main(["render", str(EXAMPLES / name), "-o", str(tmp_path / "x.png"),
                 "--size", "200"]) == 0
