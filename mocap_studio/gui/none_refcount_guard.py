"""Keep a PySide6 reference-count bug from aborting the program on Python 3.11.

Seen with PySide6 6.12.0 on CPython 3.11: every call of a Qt method that returns nothing
(``setText``, ``setData``, ``setFont``, ...) hands back ``None`` without taking a reference, so
``None``'s reference count falls by one per call. After some tens of thousands of calls (a few
minutes of plotting) CPython frees ``None`` and stops with "Fatal Python error: none_dealloc".
``True`` and ``False`` lose references the same way on some paths (seen as "bool_dealloc" at
exit after the GUI tests). Since CPython 3.12 these singletons are immortal (PEP 683) and the bug
is harmless.

``protect()`` measures whether the installed PySide6 has the bug and, only then, raises the
reference counts of ``None``, ``True`` and ``False`` by 2**40, which is what 3.12 does in
effect: they are never freed.
"""

from __future__ import annotations

import ctypes
import platform
import sys

HEADROOM = 1 << 40
PROBE_CALLS = 200

_protected = False


def void_calls_lose_none() -> bool:
    from PySide6.QtCore import QObject

    probe = QObject()
    before = sys.getrefcount(None)
    for _ in range(PROBE_CALLS):
        probe.setObjectName("probe")
    return sys.getrefcount(None) <= before - PROBE_CALLS // 2


def protect() -> bool:
    """Apply the guard when needed; True when it was applied (once per process)."""
    global _protected
    if _protected or sys.version_info >= (3, 12) or platform.python_implementation() != "CPython":
        return _protected
    if void_calls_lose_none():
        for singleton in (None, True, False):
            # ob_refcnt is the first field of every CPython object
            ctypes.c_ssize_t.from_address(id(singleton)).value += HEADROOM
        _protected = True
    return _protected
