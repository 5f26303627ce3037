"""Write files so that a crash never leaves half of one behind.

A file is written to a temporary ``.<name>.<host>-<pid>-<random>.part`` beside it, then renamed
over it. A writer killed before the rename leaves that temporary behind; the next write of the same
file removes it when it is certainly dead (see :func:`remove_stale_temporaries`), so they do not
pile up, and nothing that is not ours, or still being written, is ever touched.
"""

from __future__ import annotations

import hashlib
import os
import re
import socket
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

# A temporary of a dead writer of this machine is removed once it is this old: a writer in another
# pid namespace that shares the host name and the folder (a container) may still be writing it.
STALE_AFTER_SECONDS = 60.0
# One whose writer cannot be asked (another machine on a shared folder, or an older version's name
# without a pid) is removed after a day: our writes take seconds, never hours.
FOREIGN_STALE_AFTER_SECONDS = 86400.0
_HOST = hashlib.sha1(socket.gethostname().encode("utf-8", "surrogateescape")).hexdigest()[:8]


def _default_file_mode() -> int:
    # mkstemp makes files 0600; an output should get the mode any new file of the user gets
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_FILE_MODE = _default_file_mode()


@contextmanager
def atomic_open(path: str | Path, mode: str = "w", encoding: str | None = "utf-8", newline: str | None = None):
    """Open a temporary file beside ``path``; on success fsync it and rename it over ``path``.

    On any exception the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.{_HOST}-{os.getpid()}-", suffix=".part", dir=path.parent)
    try:
        os.chmod(tmp_name, _FILE_MODE)
        binary = "b" in mode
        with os.fdopen(fd, mode, encoding=None if binary else encoding, newline=None if binary else newline) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp_name, path)
    except BaseException:
        try:
            os.unlink(tmp_name)
        except FileNotFoundError:
            pass
        raise


def remove_stale_temporaries(path: str | Path) -> list[Path]:
    """Remove the temporaries that killed writers of ``path`` left; returns those removed.

    Only regular files of our own naming for this very target, owned by this user, are candidates.
    One of this machine is removed when its writer's pid is no longer running (and it is older than
    ``STALE_AFTER_SECONDS``); one from elsewhere when older than ``FOREIGN_STALE_AFTER_SECONDS``.
    """
    path = Path(path)
    pattern = re.compile(rf"\.{re.escape(path.name)}\.(?:([0-9a-f]{{8}})-(\d+)-)?[a-z0-9_]{{8}}\.part")
    try:
        entries = [e for e in os.scandir(path.parent) if e.name.endswith(".part")]
    except OSError:
        return []
    removed = []
    now = time.time()
    for entry in entries:
        match = pattern.fullmatch(entry.name)
        if match is None or not _is_own_regular_file(entry):
            continue
        age = now - entry.stat(follow_symlinks=False).st_mtime
        host, pid = match.group(1), match.group(2)
        if host == _HOST:
            stale = age > STALE_AFTER_SECONDS and not _pid_running(int(pid))
        else:
            stale = age > FOREIGN_STALE_AFTER_SECONDS
        if stale:
            try:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
            except OSError:
                pass
    return removed


def _is_own_regular_file(entry: os.DirEntry) -> bool:
    try:
        info = entry.stat(follow_symlinks=False)
    except OSError:
        return False
    own = not hasattr(os, "geteuid") or info.st_uid == os.geteuid()
    return entry.is_file(follow_symlinks=False) and own


def _pid_running(pid: int) -> bool:
    """Whether a process with this pid exists here; in doubt, yes (nothing is removed)."""
    if os.name != "posix":
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True
    return True


def atomic_write_text(path: str | Path, text: str) -> None:
    with atomic_open(path, "w", newline="") as fh:
        fh.write(text)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    with atomic_open(path, "wb") as fh:
        fh.write(data)
