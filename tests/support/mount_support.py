"""Real read-only and full file systems for the tests that need them (tmpfs mounts).

Tests run as root, where a folder without write permission is still writable; a tmpfs mounted
read-only, or small and filled up, fails as a lab's shared drive or a full disk does. Mounting
needs the right to (CAP_SYS_ADMIN); where it is missing the test is skipped, saying why.
"""

from __future__ import annotations

import os
import subprocess
from contextlib import contextmanager
from pathlib import Path

import pytest


@contextmanager
def tmpfs(path: Path, size_kb: int = 256):
    """A small tmpfs at ``path`` (created), unmounted afterwards; yields ``remount_read_only``."""
    path.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size_kb}k", "none", str(path)], capture_output=True, text=True
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({done.stderr.strip() or 'mount failed'})")

    def remount_read_only():
        subprocess.run(["mount", "-o", "remount,ro", str(path)], check=True, capture_output=True)

    try:
        yield remount_read_only
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


def fill(folder: Path, leave: int = 0) -> None:
    """Fill the file system of ``folder`` until fewer than ``leave`` bytes are free."""
    with open(folder / "filler", "wb") as fh:
        chunk = b"\0" * 4096
        try:
            while os.statvfs(folder).f_bavail * os.statvfs(folder).f_frsize > leave:
                fh.write(chunk)
                fh.flush()
        except OSError:
            pass
