"""The kernels' thread pool: results in order, and a lower CPU priority when a window asks."""

import os
import sys
import threading

import pytest

from mocap_studio.kernels import parallel


def test_parallel_map_keeps_order():
    assert parallel.parallel_map(lambda x: x * x, range(20)) == [x * x for x in range(20)]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="per-thread nice values are a Linux feature")
def test_workers_in_background_run_at_a_lower_priority_than_the_caller():
    if parallel.core_count() < 2:
        pytest.skip("one core: the pool runs work on the caller's thread")
    caller = os.getpriority(os.PRIO_PROCESS, threading.get_native_id())
    if caller >= 10:
        pytest.skip(f"the caller runs at nice {caller} already (a niced test run): no lower priority to see")
    parallel.run_workers_in_background(10)
    seen = parallel.parallel_map(lambda _: os.getpriority(os.PRIO_PROCESS, threading.get_native_id()), range(8))
    assert all(n >= 10 for n in seen) and caller < 10
