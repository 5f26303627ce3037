"""What a DBA iteration does after its alignment pass: the mean update, and the upper bounds
that let the next pass prune (``dba_passes``).

The series are in the lanes layout (``kernels.lanes``): sample j of series k at xt[j*K + k];
the steps of a pass are flat, cell (i, j) of series k at (i*m + j)*K + k.
"""

from __future__ import annotations

from numba import njit, uint64

from mocap_studio.kernels.step_pattern import STEP_HORIZONTAL, STEP_VERTICAL

__all__ = ["mean_update", "path_bounds", "staircase_bounds"]


@njit(nogil=True, cache=True)
def mean_update(steps, xt, n, m, kk, sums, counts, avg, path, path_len):
    """Walk every series' path back from (n-1, m-1) along its step codes, summing the samples
    aligned to each average index (series by series, each path from its end, as a backtrack
    over the cost matrix would), then avg = sums / counts. The paths are kept (path[k, p] =
    (i, j), end first) to bound the next iteration's distances."""
    K = uint64(kk)
    M = uint64(m)
    sums[:] = 0.0
    counts[:] = 0.0
    for k in range(K):
        i = n - 1
        j = m - 1
        p = 0
        path[k, 0, 0] = i
        path[k, 0, 1] = j
        sums[i] += xt[uint64(j) * K + k]
        counts[i] += 1.0
        while i > 0 or j > 0:
            s = steps[(uint64(i) * M + uint64(j)) * K + k]
            if s != STEP_HORIZONTAL:
                i -= 1
            if s != STEP_VERTICAL:
                j -= 1
            p += 1
            path[k, p, 0] = i
            path[k, p, 1] = j
            sums[i] += xt[uint64(j) * K + k]
            counts[i] += 1.0
        path_len[k] = p + 1
    for i in range(n):
        avg[i] = sums[i] / counts[i]


@njit(nogil=True, cache=True)
def path_bounds(avg, xt, kk, path, path_len, ub_ab, ub_sq):
    """Costs of the kept paths under avg, accumulated from (0, 0) in the recursion's order:
    symmetric2/abs (a diagonal step counts its cell twice) into ub_ab, squared/symmetric1 into
    ub_sq. As costs of valid paths they bound the distances from above."""
    K = uint64(kk)
    for k in range(kk):
        p = path_len[k] - 1
        i = path[k, p, 0]
        j = path[k, p, 1]
        d = avg[i] - xt[uint64(j) * K + uint64(k)]
        g_ab = abs(d)
        g_sq = d * d
        while p > 0:
            p -= 1
            ni = path[k, p, 0]
            nj = path[k, p, 1]
            d = avg[ni] - xt[uint64(nj) * K + uint64(k)]
            c = abs(d)
            g_ab = g_ab + 2.0 * c if (ni != i and nj != j) else g_ab + c
            g_sq = g_sq + d * d
            i = ni
            j = nj
        ub_ab[k] = g_ab
        ub_sq[k] = g_sq


@njit(nogil=True, cache=True)
def staircase_bounds(avg, xt, m, kk, ub_ab, ub_sq):
    """Bounds for a first alignment: the costs of the path that runs diagonally from (0, 0)
    and then straight to (n-1, m-1) (inside any Sakoe-Chiba band that reaches the end)."""
    n = avg.shape[0]
    K = uint64(kk)
    for k in range(kk):
        d = avg[0] - xt[uint64(k)]
        g_ab = abs(d)
        g_sq = d * d
        i = 0
        j = 0
        while i < n - 1 or j < m - 1:
            di = 1 if i < n - 1 else 0
            dj = 1 if j < m - 1 else 0
            i += di
            j += dj
            d = avg[i] - xt[uint64(j) * K + uint64(k)]
            c = abs(d)
            g_ab = g_ab + 2.0 * c if (di == 1 and dj == 1) else g_ab + c
            g_sq = g_sq + d * d
        ub_ab[k] = g_ab
        ub_sq[k] = g_sq
