"""Reading only regular files. A FIFO, a device or a socket where a recording or a session is
expected would block its reader forever (a FIFO waits for a writer) or never end (``/dev/zero``);
such a file is refused at once, as an ``OSError`` its caller turns into its own message."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path
from typing import BinaryIO

_KINDS = {
    stat.S_IFIFO: "a FIFO",
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFSOCK: "a socket",
    stat.S_IFDIR: "a folder",
}


class NotARegularFile(OSError):
    def __init__(self, kind: str, path: Path):
        super().__init__(errno.EINVAL, f"{kind}, not a regular file", str(path))


def open_regular(path: str | Path) -> BinaryIO:
    """``open(path, "rb")`` for a regular file (a link to one included); NotARegularFile else.
    Opening does not wait: O_NONBLOCK, which reading a regular file ignores."""
    path = Path(path)
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise NotARegularFile(_KINDS.get(stat.S_IFMT(mode), "a special file"), path)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path: str | Path, limit: int | None = None) -> bytes:
    """The bytes of a regular file (at most ``limit`` + 1 of them, so a caller can tell it is too long)."""
    with open_regular(path) as fh:
        return fh.read() if limit is None else fh.read(limit + 1)
