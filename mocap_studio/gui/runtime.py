"""The work-arounds a window full of worker threads needs, in one place: ``start()`` once, when
the QApplication exists (``gui.app.application`` does it; ``gui.workers.JobRunner`` makes sure
it ran before its thread starts), ``freeze_long_lived()`` once the window is built, and
``prepare_worker_thread()`` on each worker thread. Each says when it can go.
"""

from __future__ import annotations

import ctypes
import gc
import platform
import sys

from ..kernels.parallel import lower_this_thread_priority, run_workers_in_background

# 1. PySide6 6.12.0 on CPython 3.11 hands back None without taking a reference from every Qt
#    call that returns nothing (setText, setData, ...); after some tens of thousands of calls
#    CPython frees None: "Fatal Python error: none_dealloc" (True and False lose references the
#    same way on some paths, "bool_dealloc" at exit). The guard measures whether the installed
#    PySide6 has the bug and only then makes the three singletons effectively immortal, which is
#    what Python 3.12 does (PEP 683). pyproject asks for PySide6 < 6.12, which lacks the bug.
#    Goes when Python ≥ 3.12 is required (None is immortal there), or a PySide6 with the fix is.
REFCOUNT_HEADROOM = 1 << 40
REFCOUNT_PROBE_CALLS = 200

# 2. Python's cyclic garbage collector must run on the GUI thread only: left automatic, a
#    collection starts in whichever thread allocates (an LA thread-pool thread while a group
#    averages), and when the garbage holds a closed window or a removed plot item Qt destroys
#    widgets off the GUI thread and aborts. So automatic collection is off and a GUI-thread
#    timer collects (pyqtgraph's GarbageCollector); what lives as long as the program (modules,
#    compiled kernels, the window) is frozen out of the collector's sight, which makes a
#    collection a few ms instead of 100–200 ms. Goes when nothing Qt owns can become cyclic
#    garbage on a worker thread, i.e. never while workers allocate Python objects.
GC_INTERVAL_S = 0.5

# 3. The engine's Python parts (BFGS in LA's thread pool) compete with the GUI thread for the
#    GIL: with CPython's default 5 ms switch interval the GUI thread waited up to ~250 ms for a
#    repaint on a real group, with 0.5 ms the largest gap stays well under 100 ms. Goes when the
#    averaging holds the GIL no longer than a frame (all of it in nogil kernels) or runs in a
#    process of its own.
GUI_SWITCH_INTERVAL_S = 0.0005

# 4. Workers yield the CPU to the GUI thread and the display server: with every core computing,
#    a window at the same priority waits a whole time slice for its turn. Goes with 3.
WORKER_NICENESS = 10

_state = {"started": False, "guarded": False, "collector": None}


def none_loses_references() -> bool:
    """Does a void Qt call of the installed PySide6 drop a reference to None?"""
    from PySide6.QtCore import QObject

    probe = QObject()
    before = sys.getrefcount(None)
    for _ in range(REFCOUNT_PROBE_CALLS):
        probe.setObjectName("probe")
    return sys.getrefcount(None) <= before - REFCOUNT_PROBE_CALLS // 2


def guard_singletons() -> bool:
    """Work-around 1 where it is needed; True when applied (once per process)."""
    if _state["guarded"] or sys.version_info >= (3, 12) or platform.python_implementation() != "CPython":
        return _state["guarded"]
    if none_loses_references():
        for singleton in (None, True, False):
            ctypes.c_ssize_t.from_address(id(singleton)).value += REFCOUNT_HEADROOM  # ob_refcnt comes first
        _state["guarded"] = True
    return _state["guarded"]


def start() -> None:
    """All four work-arounds, once per process (the QApplication must exist)."""
    if _state["started"]:
        return
    from pyqtgraph.util.garbage_collector import GarbageCollector

    guard_singletons()
    _state["collector"] = GarbageCollector(interval=GC_INTERVAL_S)
    sys.setswitchinterval(min(sys.getswitchinterval(), GUI_SWITCH_INTERVAL_S))
    run_workers_in_background(WORKER_NICENESS)  # the kernels' thread pool
    _state["started"] = True


def freeze_long_lived() -> str | None:
    """Work-around 2's second half: load the engine (numba, SciPy) now rather than at the first
    averaging, then take everything alive out of future collections (call once the window is
    built). Returns why the engine could not be loaded, if it could not (averaging says it again
    where it matters)."""
    problem = None
    try:
        import mocap_studio.core.engine  # noqa: F401
    except Exception as exc:  # noqa: BLE001
        problem = f"{type(exc).__name__}: {exc}"
    gc.collect()
    gc.freeze()
    return problem


def prepare_worker_thread() -> None:
    """Work-around 4 for the calling (worker) thread."""
    lower_this_thread_priority(WORKER_NICENESS)
