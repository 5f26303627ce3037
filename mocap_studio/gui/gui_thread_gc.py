"""Python's cyclic garbage collector must only run on the GUI thread.

Left automatic, a collection starts in whichever thread happens to allocate, for instance a
thread of the LA thread pool while a group averages, and if the garbage holds a closed window or
a removed plot item, Qt destroys widgets off the GUI thread and aborts the process. Automatic
collection is therefore switched off once the window exists and a GUI-thread timer collects
instead (pyqtgraph's GarbageCollector does exactly this).

A full collection walks every tracked object, and with numba, SciPy, VTK and Qt loaded that took
100–200 ms on the GUI thread here. What exists once the window is built (modules, compiled
kernels, the widgets) lives as long as the program, so it is frozen out of the collector's sight
(``gc.freeze``) and a collection only walks what was made since: a few ms.
"""

from __future__ import annotations

import gc

_collector = None
INTERVAL_S = 0.5


def collect_on_gui_thread() -> None:
    """Install the GUI-thread collector once per process (the QApplication must exist)."""
    global _collector
    if _collector is None:
        from pyqtgraph.util.garbage_collector import GarbageCollector

        _collector = GarbageCollector(interval=INTERVAL_S)


def freeze_long_lived() -> None:
    """Take everything alive now out of future collections (call once the window is built)."""
    gc.collect()
    gc.freeze()
