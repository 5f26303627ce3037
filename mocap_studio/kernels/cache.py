"""numba's cache of the compiled kernels, dropped whole when any kernel's source changes.

numba keys a cached function on its own source file only (its time stamp and size), but a
kernel's machine code also holds every helper it calls or inlines from the other modules here
(the band, the local costs, the step patterns and the lanes of ``dtw`` inside every DBA and pose
kernel). Edit the symmetric2 step in ``dtw.py`` and, without this, every DBA kernel would go on
running the old recursion from the cache, silently. So on import the
package compares a hash of all its sources with the one the cache was built from and, when
they differ, deletes the cache files (the next call compiles again, about 20 s for all).

Only the cache beside the sources (``kernels/__pycache__``, numba's default) is handled. The
built application sets ``NUMBA_CACHE_DIR`` to a folder named after the same hash
(``mocap_studio/frozen.py``), so nothing there goes stale; a developer who sets
``NUMBA_CACHE_DIR`` by hand deletes that folder after editing a kernel.
"""

from __future__ import annotations

import os
from pathlib import Path

from mocap_studio.frozen import kernels_fingerprint

__all__ = ["drop_stale_cache"]

KERNELS = Path(__file__).resolve().parent
STAMP_NAME = "kernel-sources.sha256"


def drop_stale_cache(kernels: Path = KERNELS, environ=os.environ) -> bool:
    """Delete the cached machine code in ``kernels/__pycache__`` if it was compiled from other
    sources than the present ones; True when it did. Never raises for a read-only folder."""
    if environ.get("NUMBA_CACHE_DIR"):
        return False
    cache = kernels / "__pycache__"
    stamp = cache / STAMP_NAME
    fingerprint = kernels_fingerprint(kernels)
    try:
        if stamp.read_text() == fingerprint:
            return False
    except OSError:
        pass
    dropped = False
    for compiled in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
        try:
            compiled.unlink()
            dropped = True
        except OSError:
            pass
    try:
        cache.mkdir(exist_ok=True)
        partial = cache / f"{STAMP_NAME}.{os.getpid()}.tmp"
        partial.write_text(fingerprint)
        os.replace(partial, stamp)
    except OSError:  # a read-only install: numba then caches in the user's folder anyway
        pass
    return dropped
