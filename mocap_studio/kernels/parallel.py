"""One process-wide pool of worker threads for the nogil kernels (channels run in parallel).

A pool is created once, on first use, with one thread per core: creating threads per call
cost more than the work of a small block of channels. A task already running on a pool thread
that asks for parallel work runs it serially, so nested use cannot deadlock the pool.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import Future, ThreadPoolExecutor

__all__ = [
    "core_count",
    "lower_this_thread_priority",
    "parallel_map",
    "run_workers_in_background",
    "set_thread_count",
    "shared_pool",
    "submit",
    "thread_count",
]

_lock = threading.Lock()
_pool: ThreadPoolExecutor | None = None
_on_pool_thread = threading.local()
_thread_count: int | None = None  # None: one thread per core
_pool_size = 0


def core_count() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def thread_count() -> int:
    """Threads the kernels use in this process: one per core unless :func:`set_thread_count` said."""
    return core_count() if _thread_count is None else _thread_count


def set_thread_count(threads: int | None) -> None:
    """Use this many kernel threads in this process from now on (None: one per core).

    A worker process of a pool that runs one group per core calls it with 1: N workers with
    N threads each would put N² busy threads on N cores. A pool of another size is replaced.
    """
    global _thread_count, _pool
    with _lock:
        _thread_count = None if threads is None else max(1, int(threads))
        if _pool is not None and _pool_size != thread_count():
            _pool.shutdown(wait=False)
            _pool = None


_worker_niceness = 0


def lower_this_thread_priority(niceness: int) -> None:
    """Raise the calling thread's nice value (Linux schedules threads one by one; elsewhere, and
    when the system refuses, nothing changes)."""
    if niceness <= 0 or not hasattr(os, "setpriority"):
        return
    try:
        current = os.getpriority(os.PRIO_PROCESS, threading.get_native_id())
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), max(current, niceness))
    except OSError:
        pass


def run_workers_in_background(niceness: int = 10) -> None:
    """Give the kernel threads a lower CPU priority than the caller's, for good.

    A window calls this: averaging then takes the cores the GUI thread and the display server do
    not need, so the window never waits for a time slice while both cores compute.
    """
    global _worker_niceness
    _worker_niceness = max(_worker_niceness, niceness)
    if _pool is not None:  # threads already running lower themselves before their next task
        for _ in range(_pool_size):
            _pool.submit(lower_this_thread_priority, _worker_niceness)


def _mark_pool_thread():
    _on_pool_thread.active = True
    lower_this_thread_priority(_worker_niceness)


def shared_pool() -> ThreadPoolExecutor:
    global _pool, _pool_size
    with _lock:
        if _pool is None:
            _pool_size = thread_count()
            _pool = ThreadPoolExecutor(
                max_workers=_pool_size, thread_name_prefix="mocap-kernels", initializer=_mark_pool_thread
            )
        return _pool


def parallel_map(function, items, n_jobs: int | None = None) -> list:
    """[function(item) for item in items], spread over the pool's threads (n_jobs=1: serial)."""
    items = list(items)
    workers = thread_count() if n_jobs is None else max(1, int(n_jobs))
    if workers == 1 or len(items) <= 1 or getattr(_on_pool_thread, "active", False):
        return [function(item) for item in items]
    return list(shared_pool().map(function, items))


def submit(function, *args) -> Future:
    """function(*args) on the pool; run at once (a finished future) on a single core or when
    called from a pool thread, where waiting for another task could deadlock the pool."""
    if thread_count() == 1 or getattr(_on_pool_thread, "active", False):
        future: Future = Future()
        try:
            future.set_result(function(*args))
        except BaseException as exc:  # handed to the caller by future.result(), as the pool does
            future.set_exception(exc)
        return future
    return shared_pool().submit(function, *args)
