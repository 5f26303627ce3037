"""Worker processes that die, or whose parent dies: `kill -9` of `average --jobs 2` while its
workers start ends them too, so a caller reading the run's output through a pipe sees the pipe
close instead of waiting forever; dask workers killed under a group end the run with one line
that says how to finish it."""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import time

import pytest

from support.archive_support import ALL, average_command, run_env, write_broken_dataset
from support.processes import alive, children_of, is_pool_worker

PIPE_CLOSED_WITHIN = 30  # seconds; a worker that outlives its parent holds the pipe for good
linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the processes from /proc")


@pytest.mark.slow
@linux_only
def test_workers_killed_with_their_parent_as_they_start_release_its_output(tmp_path):
    data = write_broken_dataset(tmp_path / "data")
    proc = subprocess.Popen(
        average_command(data, tmp_path / "out", "--jobs", "2", *ALL),
        env=run_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    workers: list[int] = []
    while proc.poll() is None and not workers:
        workers = [c for c in children_of(proc.pid) if is_pool_worker(c)]
    assert workers, "the run ended without starting worker processes"
    children = children_of(proc.pid)  # the workers so far and multiprocessing's resource tracker
    proc.send_signal(signal.SIGKILL)  # the workers are still importing: not yet watching their parent
    proc.wait()
    try:
        proc.communicate(timeout=PIPE_CLOSED_WITHIN)
        closed = True
    except subprocess.TimeoutExpired:
        closed = False
    deadline = time.monotonic() + 10  # the pipe closes as the last of them exits
    while (survivors := [pid for pid in children if alive(pid)]) and time.monotonic() < deadline:
        time.sleep(0.05)
    for pid in survivors:  # never leave them running on the machine
        os.kill(pid, signal.SIGKILL)
    assert closed, f"the run's output was still held open {PIPE_CLOSED_WITHIN} s after it was killed"
    assert not survivors


def test_a_worker_whose_parent_is_already_gone_ends_at_once():
    """The parent died before the worker could ask to die with it: the worker sees it and exits."""
    not_my_parent = os.getpid()  # the child's parent is this process; it is told to watch another
    code = f"from mocap_studio.archive.worker_setup import die_with_parent; die_with_parent({not_my_parent} + 1)"
    proc = subprocess.run([sys.executable, "-c", code + "; print('still running')"], env=run_env(), capture_output=True)
    assert proc.returncode == 1 and b"still running" not in proc.stdout


@pytest.mark.slow
def test_dask_workers_killed_under_a_group_end_the_run_with_one_line_and_the_resume_hint(tmp_path):
    distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed (the cluster extra)")
    import dask

    data = write_broken_dataset(tmp_path / "data")
    # no retry on another worker: the first worker killed under a group is its last (dask's
    # default gives up after three), so one kill stands for a run of out-of-memory kills
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.CRITICAL
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        proc = subprocess.Popen(
            average_command(data, tmp_path / "out", "--scheduler", cluster.scheduler_address, *ALL),
            env=run_env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        killed = False
        while proc.poll() is None and not killed:
            busy = [worker for worker, keys in client.processing().items() if keys]
            if busy:
                os.kill(client.run(os.getpid, workers=busy)[busy[0]], signal.SIGKILL)
                killed = True
            time.sleep(0.01)
        _, stderr = proc.communicate(timeout=300)
    if not killed:
        pytest.skip("the run finished before a worker could be killed")
    assert proc.returncode == 2 and "Traceback" not in stderr, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "--resume" in lines[0] and "dask" in lines[0], stderr
