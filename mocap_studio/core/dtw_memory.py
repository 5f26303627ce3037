"""How much memory a DTW of an averaging needs, checked before it runs.

A DTW that keeps its warping path stores something for every cell of the N × M matrix, so two
recordings of 200,000 frames would need hundreds of GB and end in an out-of-memory crash after
minutes of work. Each method that aligns (NA's DBA, NA-rot's pose DTW, the aligned 3D errors)
asks :func:`require_dtw_memory` first, with its kernel's storage and how many alignments run at
once; a group over the budget (``AveragingParameters.dtw_memory_budget``, default 2 GB) is one
clear error of that group, at once, and the other groups go on.

The kernels store every cell whatever the Sakoe–Chiba band (the band saves time, not memory), so
a narrower band would not make such a group fit; the message says what does.
"""

from __future__ import annotations

from .errors import GroupError

GB = 2**30
DEFAULT_BUDGET_GB = 2.0


def dba_lanes_bytes(n: int, m: int, series: int) -> int:
    """kernels/dba.py ``dba_batch_kernel``: one int64 step per cell and series (all series in one
    pass), four DP rows of m × K floats, each series' path (n + m pairs of int64), the series
    transposed (m × K floats)."""
    return 8 * n * m * series + 8 * 4 * m * series + 16 * series * (n + m) + 8 * m * series


def pose_dtw_bytes(n: int, m: int) -> int:
    """kernels/pose.py ``dtw_path_kernel`` and ``accumulate_alignments``
    (one recording at a time): the N × M float64 products and one uint8 step per cell of the
    anti-diagonal layout, (N + M − 1) × N."""
    return 8 * n * m + (n + m - 1) * n


def require_dtw_memory(
    what: str, need_bytes: int, budget_gb: float, *, frames: str, at_once: int = 1, group: str | None = None
) -> None:
    """GroupError when ``at_once`` alignments of ``need_bytes`` each exceed the budget.

    ``what`` names the method ("NA"), ``frames`` the matrix ("2 recordings of 200000 frames")."""
    total = need_bytes * max(1, at_once)
    if total <= budget_gb * GB:
        return
    parallel = f", {at_once} at once" if at_once > 1 else ""
    raise GroupError(
        f"{what} would need about {_size(total)} of memory for its DTW ({frames}{parallel}), more than the DTW "
        f"memory budget of {budget_gb:g} GB: not averaged. Trim the recordings, average this group without "
        f"{what}, or raise --dtw-memory-budget if this machine has the memory",
        group,
    )


def _size(count: int) -> str:
    for unit, size in (("TB", 2**40), ("GB", GB), ("MB", 2**20)):
        if count >= size:
            return f"{count / size:.1f} {unit}"
    return f"{count / 1024:.0f} kB"
