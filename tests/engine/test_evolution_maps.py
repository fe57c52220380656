"""Evaluation maps: a process pool and a Dask LocalCluster give the serial result."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from engine.evolution.layouts import layout_for
from engine.evolution.loop import result, run
from engine.evolution.maps import DASK_MISSING, DaskMap, PoolMap, SerialMap, make_map
from schemas.evolution import JobSpec

SPEC = JobSpec.model_validate({
    "kind": "designs", "population": 8, "generations": 2, "seed": 11,
    "init": {"grid": {"width": 4, "height": 4}},
    "fitness": {"single_cord": 1.0, "curvature": 1.0, "grid_fit": 1.0, "novelty": 0.3}})


def _result(mapper, batches: int) -> str:
    layout = layout_for("design", SPEC.init, None)  # SPEC's kind, by the engine's name
    *_, last = run(SPEC, layout, [], mapper, batches=batches)
    return json.dumps(result(last), sort_keys=True)


@pytest.fixture(scope="module")
def serial() -> str:
    return _result(SerialMap(), 1)


def test_batching_does_not_change_the_result(serial):
    assert _result(SerialMap(), 5) == serial


@pytest.mark.slow
def test_process_pool_gives_the_serial_result(serial):
    with PoolMap(2) as pool:
        assert pool.workers == 2
        assert _result(pool, 4) == serial


@pytest.mark.slow
def test_dask_local_cluster_gives_the_serial_result(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dask_map = DaskMap(client=client)
        assert dask_map.workers == 2
        assert _result(dask_map, 4) == serial
        dask_map.close()  # a borrowed client stays open
        assert client.status == "running"


def test_make_map_choices():
    assert isinstance(make_map("serial"), SerialMap)
    with pytest.raises(ValueError, match="scheduler"):
        make_map("dask")


#: A prelude that makes this interpreter one without Dask (the ``[dask]`` extra not
#: installed): ``import distributed`` raises ImportError; nothing is uninstalled.
WITHOUT_DASK = "import sys; sys.modules['distributed'] = sys.modules['dask'] = None\n"


def test_without_dask_a_dask_map_says_what_to_install():
    code = WITHOUT_DASK + textwrap.dedent("""
        from engine.evolution.maps import DaskMap, DaskUnavailable, dask_installed, make_map
        assert not dask_installed()
        for make in (lambda: DaskMap("tcp://127.0.0.1:9"),
                     lambda: make_map("pool", dask_scheduler="tcp://127.0.0.1:9")):
            try:
                make()
            except DaskUnavailable as exc:
                print(exc)
            else:
                raise SystemExit("a Dask map without Dask")
        with make_map("serial") as serial:  # every other map works without it
            print(type(serial).__name__)
        """)
    root = Path(__file__).resolve().parents[2]  # this checkout's code, not an installed one
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=root, env={**os.environ, "PYTHONPATH": str(root)})
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines() == [DASK_MISSING, DASK_MISSING, "SerialMap"]
    assert "pip install 'celtic-canvas[dask]'" in DASK_MISSING
