"""An advisory lock on a dataset's session: one window edits it, a second one only looks.

The lock is ``flock`` on a small file beside the session (``.mocap-studio-session.lock``), held
for as long as the window has the dataset open. The kernel drops it when its process ends, in
whatever way (a crash, ``kill -9``, a power cut), so a stale lock of a dead process never blocks:
the file stays, the lock does not. The file holds who has it (host, pid, since when) for the
message of the window that is refused. Two workspaces of one process exclude each other too
(``flock`` locks belong to an open file, not to a process).

Network folders: NFS passes ``flock`` to the server (NFSv4, or v3 with lockd); some SMB mounts
and FUSE file systems keep it on one machine only, so two machines may both get the lock. The
save counter catches that case (``session_store``): a save never overwrites a copy someone else
saved since, it merges.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import time
from dataclasses import dataclass
from pathlib import Path

try:
    import fcntl
except ImportError:  # not POSIX: no lock, the save counter still protects
    fcntl = None

LOCK_SUFFIX = ".lock"


@dataclass
class SessionLock:
    path: Path
    _fd: int | None = None

    @classmethod
    def acquire(cls, path: str | Path) -> SessionLock | LockRefused:
        """The lock, or why not: another holder (LockRefused.holder) or no lock possible here."""
        path = Path(path)
        if fcntl is None:
            return LockRefused(path, None, "file locks are not available on this system")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            return LockRefused(path, None, f"cannot create the lock file: {exc.strerror or exc}")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = _read_holder(fd)
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                return LockRefused(path, holder or {}, "")
            return LockRefused(path, None, f"cannot lock: {exc.strerror or exc}")
        lock = cls(path, fd)
        lock._write_holder()
        return lock

    def _write_holder(self) -> None:
        info = {"host": socket.gethostname(), "pid": os.getpid(), "since": time.time()}
        try:
            os.ftruncate(self._fd, 0)
            os.pwrite(self._fd, json.dumps(info).encode(), 0)
        except OSError:
            pass  # a full disk: the lock holds all the same, only the message is vaguer

    @property
    def held(self) -> bool:
        return self._fd is not None

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing drops the flock
            self._fd = None

    def __del__(self):  # a workspace dropped without closing lets go, as a file object does
        self.release()


@dataclass
class LockRefused:
    path: Path
    holder: dict | None  # who holds it (may be empty if unreadable); None: no lock was possible
    problem: str  # when no lock was possible: why

    held = False

    def release(self) -> None:
        pass

    def describe(self) -> str:
        if self.holder is None:
            return f"no lock on the session ({self.problem})"
        who = describe_holder(self.holder)
        return f"the session of this dataset is open in another window{who}"


def describe_holder(holder: dict) -> str:
    parts = []
    if isinstance(holder.get("pid"), int):
        parts.append(f"process {holder['pid']}")
    if isinstance(holder.get("host"), str) and holder["host"] != socket.gethostname():
        parts.append(f"on {holder['host']}")
    since = holder.get("since")
    if isinstance(since, (int, float)) and not isinstance(since, bool):
        parts.append("since " + time.strftime("%Y-%m-%d %H:%M", time.localtime(since)))
    return f" ({', '.join(parts)})" if parts else ""


def _read_holder(fd: int) -> dict | None:
    try:
        data = json.loads(os.pread(fd, 4096, 0).decode("utf-8", "replace") or "{}")
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None
