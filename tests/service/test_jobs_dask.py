"""A job whose server evaluates on a Dask cluster (``CELTIC_DASK_SCHEDULER``) ends
with the engine's serial result — over real HTTP, with a real LocalCluster."""

from __future__ import annotations

from pathlib import Path

import pytest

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
