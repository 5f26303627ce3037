"""The DTW recursions, one cell at a time: symmetric2 (ours) and symmetric1 (tslearn's DBA).

``symmetric2`` (dtw-python naming): g(i, j) = min(g(i-1, j-1) + 2c, g(i, j-1) + c, g(i-1, j) + c)
with c the local cost of (i, j); g(0, 0) = c(0, 0); distance = g(N-1, M-1). Every kernel
evaluates a cell through ``symmetric2_step`` -- the same candidates, compared in the same order
-- which is why the single-pair, the batched and the path kernels give bit-identical distances.
The step taken into a cell is chosen with dtw-python's tie rule (first minimum among diagonal,
(i, j-1), (i-1, j)), so a path backtracked from the step codes is dtw-python's path.

``symmetric1`` with the squared cost and tslearn's tie rule (diagonal, (i-1, j), (i, j-1)) is
the alignment of tslearn's ``dtw_barycenter_averaging``, which DBA's ``refine`` replays.

The comparisons are written as selects (``x if t < best else y``), not branches: the lane
loops that call these vectorise only so.
"""

from __future__ import annotations

from numba import njit

__all__ = ["STEP_DIAGONAL", "STEP_HORIZONTAL", "STEP_VERTICAL", "symmetric1_step", "symmetric2_step"]

# Step codes stored per cell: where the optimal path into (i, j) came from.
STEP_DIAGONAL = 0
STEP_HORIZONTAL = 1  # from (i, j-1)
STEP_VERTICAL = 2  # from (i-1, j)


@njit(inline="always")
def symmetric2_step(diagonal, left, up, cost):
    """(g(i, j), step) from g(i-1, j-1), g(i, j-1), g(i-1, j) and the local cost of (i, j)."""
    best = diagonal + 2.0 * cost
    t = left + cost
    step = STEP_HORIZONTAL if t < best else STEP_DIAGONAL
    best = t if t < best else best
    t = up + cost
    step = STEP_VERTICAL if t < best else step
    best = t if t < best else best
    return best, step


@njit(inline="always")
def symmetric1_step(diagonal, up, left, cost):
    """tslearn's (g(i, j), step): min(g(i-1, j-1), g(i-1, j), g(i, j-1)) + cost, first minimum
    in that order."""
    best = diagonal
    step = STEP_VERTICAL if up < best else STEP_DIAGONAL
    best = up if up < best else best
    step = STEP_HORIZONTAL if left < best else step
    best = left if left < best else best
    return best + cost, step
