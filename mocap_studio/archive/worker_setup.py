"""A worker process's threads, and its end when the process that started it is gone.

N worker processes on N cores, each with one kernel thread per core, would run N² busy threads
on N cores: a worker's kernel pool gets its share of the cores instead. BLAS gets one thread per
process, as in the command's own process (``kernels/blas_threads.py``: the pool is the
parallelism, and OpenBLAS takes the limit from the main thread only), so it is taken where a
worker runs its main thread: a pool worker's initializer, a dask worker's plugin ``setup``.

A pool worker ignores Ctrl-C (the parent stops it) and dies with its parent, even when the parent
is killed with SIGKILL while the worker is still starting: the parent's process id is handed over
(a worker asking for its parent once the parent is gone would get the reaper's and watch that),
the kernel is asked to kill the worker when the parent dies (Linux's ``PR_SET_PDEATHSIG``; a
watching thread elsewhere), and a parent that died before that is seen at once. A worker writes
nothing to standard output, so it lets go of the caller's (a caller reading it through a pipe
would otherwise wait as long as any worker lives).
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

from ..kernels.blas_threads import one_blas_thread_for_the_process
from ..kernels.parallel import core_count, set_thread_count

_applied: int | None = None
_PR_SET_PDEATHSIG = 1  # <sys/prctl.h>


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


def start_pool_worker(threads: int, parent: int) -> None:
    """Initializer of a process-pool worker; ``parent``: the process id of the pool's owner."""
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _release_standard_output()
    one_blas_thread_for_the_process()  # the initializer runs on the worker's main thread
    use_threads(threads)


def worker_pool(workers: int, threads: int) -> ProcessPoolExecutor:
    """``workers`` spawned processes with ``threads`` kernel threads each, dying with this one.

    spawn, not fork: this process may already run the kernels' threads, which fork cannot copy.
    On Linux the workers die with the *thread* that starts them (``PR_SET_PDEATHSIG`` follows the
    thread), so a pool is used on the thread that made it, as the command's main thread does."""
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=start_pool_worker,
        initargs=(threads, os.getpid()),
    )


def die_with_parent(parent: int) -> None:
    """End this process when ``parent`` ends; at once if it already has."""
    if not _kill_me_when_my_parent_dies():
        threading.Thread(target=_exit_when_orphaned, args=(parent,), daemon=True, name="parent-watch").start()
    if os.getppid() != parent:  # it died before we asked: nobody would send the signal
        os._exit(1)


def _kill_me_when_my_parent_dies() -> bool:
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _release_standard_output() -> None:
    """Point this process's standard output at the null device: its results go back through the
    pool's pipes, and the caller's stdout must close when the caller's process ends."""
    try:
        sys.stdout.flush()
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.close(null)
    except OSError:
        pass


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
