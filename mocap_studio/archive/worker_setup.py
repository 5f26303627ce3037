"""A worker process's threads, and its end when the process that started it is gone.

N worker processes on N cores, each with one kernel thread per core, would run N² busy threads
on N cores: a worker's kernel pool gets its share of the cores instead. BLAS gets one thread per
process, as in the command's own process (``kernels/blas_threads.py``: the pool is the
parallelism, and OpenBLAS takes the limit from the main thread only), so it is taken where a
worker runs its main thread: a pool worker's initializer, a dask worker's plugin ``setup``.
A pool worker ignores Ctrl-C (the parent stops it) and exits when its parent dies, even by
SIGKILL, rather than wait forever for work.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

from ..kernels.blas_threads import one_blas_thread_for_the_process
from ..kernels.parallel import core_count, set_thread_count

_applied: int | None = None


def use_threads(threads: int | None) -> None:
    """Limit this process's kernel threads; None: in a dask worker, cores ÷ its threads,
    elsewhere leave them as they are (one per core)."""
    global _applied
    if threads is None:
        threads = _dask_worker_share()
        if threads is None:
            return
    if threads != _applied:
        set_thread_count(threads)
        _applied = threads


def _dask_worker_share() -> int | None:
    if "distributed" not in sys.modules:
        return None
    from distributed import get_worker

    try:
        worker = get_worker()
    except ValueError:  # not running on a dask worker
        return None
    return max(1, core_count() // max(1, worker.state.nthreads))


def start_pool_worker(threads: int) -> None:
    """Initializer of a process-pool worker."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    threading.Thread(target=_exit_when_orphaned, args=(parent,), daemon=True, name="parent-watch").start()
    one_blas_thread_for_the_process()  # the initializer runs on the worker's main thread
    use_threads(threads)


def dask_worker_plugin():
    """A plugin that gives every worker of a dask cluster, present and future, one BLAS thread."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class OneBlasThread(WorkerPlugin):
        name = "mocap-studio-one-blas-thread"

        def setup(self, worker):  # called on the worker process's main thread
            one_blas_thread_for_the_process()

    return OneBlasThread()


def _exit_when_orphaned(parent: int, every: float = 0.5) -> None:
    while os.getppid() == parent:
        time.sleep(every)
    os._exit(1)


def kernel_compiles() -> tuple[int, int]:
    """(kernels numba compiled in this process, kernels it loaded from its on-disk cache): a
    worker with a warm cache compiles none (a compile of every kernel takes ~20 s)."""
    import importlib
    import pkgutil

    from .. import kernels

    compiled = loaded = 0
    for info in pkgutil.iter_modules(kernels.__path__):
        for value in vars(importlib.import_module(f"{kernels.__name__}.{info.name}")).values():
            stats = getattr(value, "stats", None)
            if hasattr(stats, "cache_misses"):
                compiled += sum(stats.cache_misses.values())
                loaded += sum(stats.cache_hits.values())
    return compiled, loaded
