"""Run BLAS on one thread while the pose kernels' matrix products run on the pool's threads.

The pose DTW kernels do one matrix product per cost matrix (numba's np.dot calls the BLAS that
scipy ships). OpenBLAS would split each of those small products over all cores, from every pool
thread at once; on two cores that measured 20–50× slower than one BLAS thread per product
(its worker threads spin and wait for cores the pool already uses). The pool is the
parallelism, so BLAS gets one thread for as long as any caller is inside the context; the
limit is counted, so overlapping callers on several threads restore it only when the last
one leaves.

Where the limit is taken matters: OpenBLAS 0.3.30 (numpy's and scipy's wheels here) applies a
thread count set on the main thread to every thread and ignores one set on any other thread.
Measured on NA-rot of a suit group run on a pool thread: the context entered there left two
BLAS threads and cost 15–30× the CPU of the same call under a limit taken on the main thread.
The engine runs its work on the pool, and the window averages on a worker thread, so the
product's entry point (``cli.main``) calls :func:`one_blas_thread_for_the_process` once, on the
main thread; the context then changes nothing, and still helps a caller on the main thread that
did not (a script, a test, a benchmark).
"""

from __future__ import annotations

import threading
from contextlib import contextmanager

__all__ = ["one_blas_thread_for_the_process", "single_threaded_blas"]

_lock = threading.Lock()
_depth = 0
_limiter = None
_controller = None
_for_the_process = None


def _blas_controller():
    global _controller
    if _controller is None:
        import scipy.linalg.cython_blas  # noqa: F401 -- the BLAS numba calls, loaded before the scan
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
    return _controller


@contextmanager
def single_threaded_blas():
    global _depth, _limiter
    with _lock:
        if _depth == 0:
            _limiter = _blas_controller().limit(limits=1, user_api="blas")
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                _limiter.restore_original_limits()
                _limiter = None


def one_blas_thread_for_the_process() -> bool:
    """One BLAS thread from now on, for every thread; True when taken (on the main thread)."""
    global _for_the_process
    if threading.current_thread() is not threading.main_thread():
        return False
    with _lock:
        if _for_the_process is None:
            _for_the_process = _blas_controller().limit(limits=1, user_api="blas")
    return True
