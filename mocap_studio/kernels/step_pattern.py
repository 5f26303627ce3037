"""The DTW recursions, one cell at a time: symmetric2 (ours), symmetric1 (the pose DTW of
NA-rot) and tslearn's symmetric1 (DBA's replay of tslearn).

``symmetric2`` (dtw-python naming): g(i, j) = min(g(i-1, j-1) + 2c, g(i, j-1) + c, g(i-1, j) + c)
with c the local cost of (i, j); g(0, 0) = c(0, 0); distance = g(N-1, M-1). Every kernel
evaluates a cell through ``symmetric2_step`` -- the same candidates, compared in the same order
-- which is why the single-pair, the batched and the path kernels give bit-identical distances.
The step taken into a cell is chosen with dtw-python's tie rule (first minimum among diagonal,
(i, j-1), (i-1, j)), so a path backtracked from the step codes is dtw-python's path.

``symmetric1`` adds the cost once on every step, with the same tie rule (``pose_dtw``). With the
squared cost and tslearn's tie rule (diagonal, (i-1, j), (i, j-1)) it is the alignment of
tslearn's ``dtw_barycenter_averaging``, which DBA's ``refine`` replays (``tslearn_step``).

The comparisons are written as selects (``x if t < best else y``), not branches: the lane
loops that call these vectorise only so.
"""

from __future__ import annotations

from numba import njit

__all__ = [
    "STEP_DIAGONAL",
    "STEP_HORIZONTAL",
    "STEP_VERTICAL",
    "symmetric1_step",
    "symmetric2_step",
    "tslearn_step",
]

# Step codes stored per cell: where the optimal path into (i, j) came from.
STEP_DIAGONAL = 0
STEP_HORIZONTAL = 1  # from (i, j-1)
STEP_VERTICAL = 2  # from (i-1, j)


@njit(inline="always")
def symmetric2_step(diagonal, left, up, cost):
    """(g(i, j), step) from g(i-1, j-1), g(i, j-1), g(i-1, j) and the local cost of (i, j)."""
    return _first_minimum(diagonal + 2.0 * cost, left + cost, up + cost)


@njit(inline="always")
def symmetric1_step(diagonal, left, up, cost):
    """symmetric1 (every step adds the cost once) with dtw-python's tie rule, as symmetric2_step."""
    return _first_minimum(diagonal + cost, left + cost, up + cost)


@njit(inline="always")
def _first_minimum(from_diagonal, from_left, from_up):
    best = from_diagonal
    step = STEP_HORIZONTAL if from_left < best else STEP_DIAGONAL
    best = from_left if from_left < best else best
    step = STEP_VERTICAL if from_up < best else step
    best = from_up if from_up < best else best
    return best, step


@njit(inline="always")
def tslearn_step(diagonal, up, left, cost):
    """tslearn's (g(i, j), step): min(g(i-1, j-1), g(i-1, j), g(i, j-1)) + cost, first minimum
    in that order."""
    best = diagonal
    step = STEP_VERTICAL if up < best else STEP_DIAGONAL
    best = up if up < best else best
    step = STEP_HORIZONTAL if left < best else step
    best = left if left < best else best
    return best + cost, step
