"""A job whose server evaluates on a Dask cluster (``CELTIC_DASK_SCHEDULER``) ends
with the engine's serial result — over real HTTP, with a real LocalCluster; and a
server told to use Dask where the ``[dask]`` extra is not installed refuses to start,
naming the setting and the extra."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from engine.evolution.maps import DASK_MISSING
from tests.service.jobs_support import (
    assert_same_result,
    client_of,
    engine_result,
    finished,
    post_job,
    serving,
    wait_for,
)

SPEC = {"kind": "designs", "population": 6, "generations": 2, "seed": 5,
        "init": {"grid": {"width": 3, "height": 3}},
        "fitness": {"single_cord": 1.0, "curvature": 1.0, "grid_fit": 1.0}}


@pytest.mark.slow(seconds=10)
def test_a_job_on_a_dask_cluster_gives_the_serial_result(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with serving(tmp_path, CELTIC_DASK_SCHEDULER=cluster.scheduler_address) as srv, \
                client_of(srv) as c:
            job = wait_for(c, post_job(c, SPEC)["id"], finished)
            assert job["status"] == "succeeded", job
            assert_same_result(c, job, engine_result(SPEC))
        # The cluster did the evaluations: its worker ran our batch function.
        with distributed.Client(cluster) as client:
            names = client.run_on_scheduler(
                lambda dask_scheduler: [str(k) for k in dask_scheduler.task_prefixes])
        assert any("evaluate_batch" in name for name in names), names


#: A prelude that makes this interpreter one without Dask (the ``[dask]`` extra not
#: installed): ``import distributed`` raises ImportError; nothing is uninstalled.
WITHOUT_DASK = "import sys; sys.modules['distributed'] = sys.modules['dask'] = None\n"
ROOT = Path(__file__).resolve().parents[2]  # this checkout's code, not an installed one


def _without_dask(code: str, tmp_path: Path, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", WITHOUT_DASK + textwrap.dedent(code)],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path,
                          env={**os.environ, "PYTHONPATH": str(ROOT), **env})


def test_without_dask_the_server_refuses_a_dask_scheduler_naming_it(tmp_path: Path) -> None:
    # `celtic serve`: one line naming the setting and what to install, exit status 2,
    # before anything listens (a server that started would not return).
    serve = _without_dask("""
        from service.cli import main
        raise SystemExit(main(["serve", "--port", "9"]))
        """, tmp_path, CELTIC_DASK_SCHEDULER="tcp://127.0.0.1:9",
        CELTIC_DATA_DIR=str(tmp_path))
    assert serve.returncode == 2, serve.stderr
    assert serve.stderr == (f"celtic: invalid setting CELTIC_DASK_SCHEDULER: a scheduler is "
                            f"set, but {DASK_MISSING}\n")
    assert serve.stdout == "" and not (tmp_path / "celtic.db").exists()
    # The settings themselves, as tests and create_app build them: the field is named.
    settings = _without_dask("""
        from pydantic import ValidationError
        from service.settings import Settings
        Settings()  # no scheduler: nothing needs Dask, and nothing imports it
        try:
            Settings(dask_scheduler="tcp://127.0.0.1:9")
        except ValidationError as exc:
            (error,) = exc.errors()
            print(error["loc"], error["msg"])
        import service.app  # the whole service imports without it
        """, tmp_path)
    assert settings.returncode == 0, settings.stderr
    assert settings.stdout == (f"('dask_scheduler',) Value error, a scheduler is set, but "
                               f"{DASK_MISSING}\n")
