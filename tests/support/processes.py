"""The processes a run starts, seen from /proc (Linux): its children, the pool's workers, who lives."""

from __future__ import annotations

from pathlib import Path


def children_of(pid: int) -> list[int]:
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def is_pool_worker(pid: int) -> bool:
    """A process of the pool (not multiprocessing's resource tracker, also a child)."""
    try:
        return b"spawn_main" in Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return False


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False
