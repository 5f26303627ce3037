"""What the frozen (PyInstaller) application sets up before numba, Qt or VTK are imported.

Run by the bundle's runtime hook (``packaging/rthook_numba_cache.py``) ahead of the program; in a
normal Python environment it does nothing. Imports only the standard library.

numba writes compiled kernels (``cache=True``) beside their source by default, which is the
read-only install folder in a built application. The bundle ships the kernels' ``.py`` files, so
numba's user-provided cache locator can put the cache in a per-user folder instead. numba keys a
frozen program's cache on the executable alone, which does not change when only the kernels'
sources do, so the folder is named after a hash of those sources: a rebuilt application never
loads machine code compiled from older kernels.

The build compiles the kernels once into the bundle (``numba-cache``, see ``packaging/build.sh``),
so that a fresh user profile's first averaging takes no longer than the second: at start the
shipped cache files are copied into the user's cache folder, into the sub-folder numba looks in
for the kernels of *this* install location (numba names it after the source folder's path). A
machine whose CPU differs from the build machine's does not match their index and compiles, once,
as before.
"""

from __future__ import annotations

import hashlib
import os
import stat
import sys
import tempfile
from pathlib import Path

APP_CACHE_NAME = "mocap-studio"
SHIPPED_CACHE = "numba-cache"  # in the bundle: the kernels as compiled by the build
CACHE_SUFFIXES = (".nbi", ".nbc")


def is_frozen() -> bool:
    return bool(getattr(sys, "frozen", False))


def bundle_root() -> Path:
    """The folder holding the bundled modules and data (``_internal`` in a one-folder build)."""
    return Path(getattr(sys, "_MEIPASS", Path(sys.executable).resolve().parent))


def user_cache_root(environ: dict[str, str] | None = None) -> Path:
    environ = os.environ if environ is None else environ
    base = environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / APP_CACHE_NAME


def kernels_fingerprint(kernels_folder: Path) -> str:
    """A short hash of the kernels' sources (names and bytes), stable across runs and machines."""
    digest = hashlib.sha256()
    for source in sorted(kernels_folder.glob("*.py")):
        digest.update(source.name.encode("utf-8") + b"\0")
        digest.update(source.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def _writable_folder(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK | os.X_OK)


def numba_cache_folder(bundle: Path, environ: dict[str, str] | None = None) -> Path:
    """``~/.cache/mocap-studio/numba/<fingerprint>``, or a private temporary folder when home is not writable."""
    fingerprint = kernels_fingerprint(bundle / "mocap_studio" / "kernels")
    folder = user_cache_root(environ) / "numba" / fingerprint
    if _writable_folder(folder):
        return folder
    fallback = _private_temporary_folder() / "numba" / fingerprint
    fallback.mkdir(mode=0o700, parents=True, exist_ok=True)
    return fallback


def _private_temporary_folder() -> Path:
    """``$TMPDIR/mocap-studio-<uid>``, only if this user alone can write it; else a fresh one.

    numba loads machine code from its cache, so a folder someone else created (or can write)
    in a shared temporary directory must never be used.
    """
    uid = os.getuid() if hasattr(os, "getuid") else None
    shared = Path(tempfile.gettempdir()) / f"{APP_CACHE_NAME}-{uid if uid is not None else 'user'}"
    try:
        shared.mkdir(mode=0o700)
    except FileExistsError:
        pass
    except OSError:
        return Path(tempfile.mkdtemp(prefix=f"{APP_CACHE_NAME}-"))
    try:
        status = shared.lstat()
    except OSError:
        return Path(tempfile.mkdtemp(prefix=f"{APP_CACHE_NAME}-"))
    is_private_folder = (
        stat.S_ISDIR(status.st_mode)
        and (uid is None or status.st_uid == uid)
        and not status.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
    )
    return shared if is_private_folder else Path(tempfile.mkdtemp(prefix=f"{APP_CACHE_NAME}-"))


def numba_cache_subpath(source_folder: Path) -> str:
    """The sub-folder of NUMBA_CACHE_DIR where numba keeps the functions of ``source_folder``:
    its name and the SHA-1 of its absolute path (``_CacheLocator.get_suitable_cache_subpath``,
    the same from numba 0.49 to 0.68 at least; if it ever changes, the kernels compile once)."""
    path = os.path.abspath(source_folder)
    return f"{os.path.basename(path)}_{hashlib.sha1(path.encode()).hexdigest()}"


def install_shipped_cache(bundle: Path, cache_folder: Path) -> int:
    """Copy the bundle's compiled kernels where numba will look for them; the files copied."""
    shipped = bundle / SHIPPED_CACHE
    if not shipped.is_dir():
        return 0
    target = cache_folder / numba_cache_subpath(bundle / "mocap_studio" / "kernels")
    target.mkdir(parents=True, exist_ok=True)
    copied = 0
    for source in sorted(shipped.iterdir()):
        destination = target / source.name
        if source.suffix not in CACHE_SUFFIXES or destination.exists():
            continue  # what numba wrote there itself is newer than anything shipped
        temporary = target / f".{source.name}.{os.getpid()}.part"
        temporary.write_bytes(source.read_bytes())
        os.replace(temporary, destination)
        copied += 1
    return copied


def configure_frozen_environment(environ: dict[str, str] | None = None) -> None:
    """Point numba's cache at a writable per-user folder (the user's own NUMBA_CACHE_DIR wins) and
    put the kernels compiled by the build there."""
    if not is_frozen():
        return
    environ = os.environ if environ is None else environ
    if "numba" in sys.modules:
        # numba reads NUMBA_CACHE_DIR once, on import; setting it later would silently do nothing
        raise RuntimeError("mocap_studio.frozen must run before numba is imported")
    if not environ.get("NUMBA_CACHE_DIR"):
        environ["NUMBA_CACHE_DIR"] = str(numba_cache_folder(bundle_root(), environ))
    try:
        install_shipped_cache(bundle_root(), Path(environ["NUMBA_CACHE_DIR"]))
    except OSError:
        pass  # no room or no permission: the kernels compile on first use instead
