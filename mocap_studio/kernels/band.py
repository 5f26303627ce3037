"""The Sakoe-Chiba band shared by every DTW and DBA kernel (docs/method.md §5).

Cells with |i - j| <= window (raw indices, as dtw-python's ``"sakoechiba"`` window; window < 0
in the kernels: no band). ``window`` is the band's half-width, in samples, in every wrapper and
kernel. A band narrower than |N - M| leaves the end cell unreachable, so the wrappers refuse it.
"""

from __future__ import annotations

from numba import njit

__all__ = ["band_columns", "band_rows_on_diagonal", "window_code"]


@njit(inline="always")
def band_columns(i, m, window):
    """The columns jlo..jhi of row i (of a DP with m columns) inside the band."""
    if window < 0:
        return 0, m - 1
    return max(i - window, 0), min(i + window, m - 1)


@njit(inline="always")
def band_rows_on_diagonal(d, n, m, window):
    """The rows ilo..ihi of anti-diagonal d (the cells (i, d - i)) inside the n x m matrix and
    the band: |i - (d - i)| <= window, i.e. ceil((d - window) / 2) <= i <= floor((d + window) / 2)."""
    ilo = max(d - (m - 1), 0)
    ihi = min(d, n - 1)
    if window >= 0:
        ilo = max(ilo, (d - window + 1) // 2)
        ihi = min(ihi, (d + window) // 2)
    return ilo, ihi


def window_code(window, n: int, m: int) -> int:
    """The kernels' window (-1: none) for series of lengths n and m; a clear error when the band
    cannot reach the end cell."""
    if window is None:
        return -1
    w = int(window)
    if w < 0:
        raise ValueError(f"window must be >= 0 or None; got {window}")
    if abs(n - m) > w:
        raise ValueError(
            f"Sakoe-Chiba window {w} is too narrow for lengths {n} and {m}: "
            "the end cell is unreachable (need window >= |N - M|)"
        )
    return w
