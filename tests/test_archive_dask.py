"""`average --scheduler` (issue 15): groups on a dask.distributed cluster give the templates and
report of `--jobs 1`; a bad file fails its group on a worker and the others finish. One cluster
(two worker processes) serves the module; `--scheduler local` starts its own once."""

from __future__ import annotations

import logging

import pytest

from archive_support import ALL, assert_same_outputs, average, averaged_groups, read_report, write_broken_dataset

distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed (the cluster extra)")


@pytest.fixture(scope="module")
def scheduler():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster:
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
