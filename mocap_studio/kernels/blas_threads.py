"""Run BLAS on one thread while the pose kernels' matrix products run on the pool's threads.

The pose DTW kernels do one matrix product per cost matrix (numba's np.dot calls the BLAS that
scipy ships). OpenBLAS would split each of those small products over all cores, from every pool
thread at once; on two cores that measured 20–50× slower than one BLAS thread per product
(its worker threads spin and wait for cores the pool already uses). The pool is the
parallelism, so BLAS gets one thread for as long as any caller is inside the context; the
limit is counted, so overlapping callers on several threads restore it only when the last
one leaves.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager

__all__ = ["single_threaded_blas"]

_lock = threading.Lock()
_depth = 0
_limiter = None
_controller = None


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
