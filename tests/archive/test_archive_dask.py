"""`average --scheduler`: groups on a dask.distributed cluster give the templates and
report of `--jobs 1`; a bad file fails its group on a worker and the others finish. One cluster
(two worker processes) serves the module; `--scheduler local` starts its own once."""

from __future__ import annotations

import logging
import os

import pytest

from support.archive_support import (
    ALL,
    assert_same_outputs,
    average,
    averaged_groups,
    read_report,
    write_broken_dataset,
)

distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed (the cluster extra)")


BLAS_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


@pytest.fixture(scope="module", autouse=True)
def environment_kept():
    """A LocalCluster's nannies put their workers' variables (OPENBLAS_NUM_THREADS=1, ...) into
    this process's environment: taken back, so that no later test's subprocess inherits them."""
    saved = dict(os.environ)
    yield
    os.environ.clear()
    os.environ.update(saved)


@pytest.fixture(scope="module")
def scheduler():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
    ) as cluster:
        yield cluster.scheduler_address


def test_groups_on_a_scheduler_give_the_templates_and_report_of_jobs_1(scheduler, demo_average, tmp_path):
    dataset, reference, _ = demo_average
    out = tmp_path / "out"
    proc = average(dataset, out, "--scheduler", scheduler)
    assert_same_outputs(out, reference)
    assert f"the dask scheduler at {scheduler}" in proc.stdout
    assert averaged_groups(proc.stdout) == [g["path"] for g in read_report(reference)["groups"]]


def test_scheduler_local_starts_a_cluster_and_gives_the_same(demo_average, tmp_path):
    dataset, reference, _ = demo_average
    out = tmp_path / "out"
    proc = average(dataset, out, "--scheduler", "local", "--jobs", "2")
    assert "a local dask cluster of 2 worker processes" in proc.stdout
    assert_same_outputs(out, reference)


def test_a_bad_file_fails_its_group_on_a_worker_and_the_others_finish(scheduler, tmp_path):
    root = write_broken_dataset(tmp_path / "data")
    serial = average(root, tmp_path / "serial", "--jobs", "1", *ALL, expect=1)
    clustered = average(root, tmp_path / "cluster", "--scheduler", scheduler, *ALL, expect=1)
    report = read_report(tmp_path / "cluster")
    assert report == read_report(tmp_path / "serial")
    groups = {g["path"]: g for g in report["groups"]}
    assert groups["kicks/broken"]["errors"][0]["file"] == "kicks/broken/sample2.bvh"
    assert groups["kicks/clean"]["channels"]
    assert sorted(clustered.stderr.splitlines()) == sorted(serial.stderr.splitlines())


def test_every_worker_of_a_cluster_gets_one_blas_thread(tmp_path, monkeypatch):
    """Nannies give their workers OPENBLAS_NUM_THREADS=1 by default; a cluster configured
    otherwise (or workers started without a nanny) get one BLAS thread from our plugin."""
    import dask

    from mocap_studio.archive.dask_executor import DaskExecutor
    from support.archive_support import threads_here

    environ = {"MALLOC_TRIM_THRESHOLD_": 65536}  # the default without the BLAS variables
    for name in BLAS_VARIABLES:  # nor from this process (an earlier cluster's nannies set them)
        monkeypatch.delenv(name, raising=False)
    with (
        dask.config.set({"distributed.nanny.pre-spawn-environ": environ}),
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
        ) as cluster,
    ):
        with distributed.Client(cluster.scheduler_address) as client:
            before = client.submit(threads_here, pure=False).result()
            executor = DaskExecutor(cluster.scheduler_address)
            after = client.submit(threads_here, pure=False).result()
            executor.close()
    assert after[1:] == ([1], [1])  # seen from the worker's main thread and from the task's thread
    if (os.cpu_count() or 1) > 1:  # one core: one BLAS thread anyway
        assert before[1] != [1]
