"""DTW between pose sequences (docs/method.md §12 NA-rot and §13 alignment).

A pose is one frame's root-relative joint positions flattened to a vector (J·3). Local cost
between two poses = the sum over joints of squared distances = ‖a − b‖². A whole cost matrix
is one matrix product: ‖a_i‖² + ‖b_j‖² − 2·a_i·b_j, with negative round-off clamped to 0 (the
product is the floor of the work; the DP over the matrix costs about as much again).

Step pattern ``symmetric1`` (dtw-python naming): every step (diagonal, horizontal, vertical)
adds the local cost once; g(0, 0) = c(0, 0); distance = g(N−1, M−1). Ties between the
candidates g(i−1, j−1) + c, g(i, j−1) + c, g(i−1, j) + c go to the first of them in that order,
as in dtw-python, and the path is backtracked from the step chosen at fill time, so paths equal
dtw-python's. Optional Sakoe–Chiba band: cells with |i − j| ≤ window. Kernels are ``nogil``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.band import band_rows_on_diagonal, window_code
from mocap_studio.kernels.dtw_path import walk_back
from mocap_studio.kernels.step_pattern import symmetric1_step

__all__ = [
    "pairwise_pose_dtw",
    "pose_cost_matrix",
    "pose_dtw",
    "pose_dtw_distance",
]


@njit(nogil=True, cache=True)
def row_norms(x):
    """(N,) squared norms of the rows of x (N, D)."""
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        s = 0.0
        for d in range(x.shape[1]):
            s += x[i, d] * x[i, d]
        out[i] = s
    return out


@njit(nogil=True, cache=True)
def matrix_product(a, b_t, out):
    """out (N, M) = a (N, D) · b_t (D, M), both C-contiguous (BLAS)."""
    np.dot(a, b_t, out)


@njit(nogil=True, cache=True)
def squared_cost_matrix(a, a_sq, b_t, b_sq, out):
    """out (N, M) = ‖a_i − b_j‖² from a (N, D), b_t (D, M) = bᵀ and their squared row norms,
    with the arithmetic of symmetric1_sweep."""
    np.dot(a, b_t, out)
    for i in range(out.shape[0]):
        ai = a_sq[i]
        for j in range(out.shape[1]):
            v = ai + b_sq[j] - 2.0 * out[i, j]
            out[i, j] = v if v > 0.0 else 0.0


@njit(nogil=True, cache=True)
def symmetric1_sweep(products, a_sq, b_sq, window, steps, keep_steps):
    """symmetric1 distance from the raw products P = a·bᵀ (N, M) and the squared row norms:
    c(i, j) = max(a_sq[i] + b_sq[j] − 2·P[i, j], 0). With keep_steps, steps (N + M − 1, N)
    uint8 gets at [i + j, i] the step chosen into cell (i, j).

    Anti-diagonal sweep: the cells of one anti-diagonal depend only on the two before it, so the
    inner loop carries no dependency and vectorises. Buffers hold cell i at index i + 1;
    index 0 and the index just past each diagonal's cells are kept at inf for the
    neighbours outside the matrix or the band. Unsigned offsets spare numba's negative-index
    checks."""
    n, m = products.shape
    flat = products.ravel()
    b_rev = b_sq[::-1].copy()
    g2 = np.full(n + 1, np.inf)  # diagonal d − 2
    g1 = np.full(n + 1, np.inf)  # diagonal d − 1
    g0 = np.full(n + 1, np.inf)  # diagonal d
    one = uint64(1)
    stride = uint64(m - 1)  # flat[d + i·(M − 1)] = P[i, d − i]
    for d in range(n + m - 1):
        ilo, ihi = band_rows_on_diagonal(d, n, m, window)
        g0[ilo] = np.inf
        if ihi + 2 <= n:
            g0[ihi + 2] = np.inf
        if d == 0:
            c = a_sq[0] + b_sq[0] - 2.0 * flat[0]
            g0[1] = c if c > 0.0 else 0.0
        elif ilo <= ihi:
            du = uint64(d)
            b_off = uint64(m - 1 - d + ilo)  # b_rev[b_off + t] = b_sq[d − i]
            base = uint64(ilo)
            row = du * uint64(n)
            for t in range(uint64(ihi - ilo + 1)):
                i = base + t
                c = a_sq[i] + b_rev[b_off + t] - 2.0 * flat[du + i * stride]
                c = c if c > 0.0 else 0.0
                best, s = symmetric1_step(g2[i], g1[i + one], g1[i], c)
                g0[i + one] = best
                if keep_steps:
                    steps[row + i] = s
        g2, g1, g0 = g1, g0, g2
    return g1[n]


@njit(nogil=True, cache=True)
def backtrack_diagonal(steps, n, m):
    """Warping path (P, 2) int64 from (0, 0) to (n − 1, m − 1), read from symmetric1_sweep's steps."""
    return walk_back(_step_on_diagonal, steps, n, m)


@njit(inline="always")
def _step_on_diagonal(steps, n, i, j):
    return steps[(i + j) * n + i]


@njit(nogil=True, cache=True)
def dtw_path_kernel(a, a_sq, b_t, b_sq, window):
    """(distance, path (P, 2)) of a (N, D) against b given as b_t (D, M) = bᵀ, squared row norms."""
    n = a.shape[0]
    m = b_t.shape[1]
    products = np.empty((n, m))
    np.dot(a, b_t, products)
    steps = np.empty((n + m - 1) * n, dtype=np.uint8)
    distance = symmetric1_sweep(products, a_sq, b_sq, window, steps, True)
    return distance, backtrack_diagonal(steps, n, m)


@njit(nogil=True, cache=True)
def pairwise_distances_kernel(poses, poses_t, norms, pairs, window, out):
    """out[p] = symmetric1 distance between poses[a] and poses[b] for (a, b) = pairs[p];
    poses (K, N, D), poses_t (K, D, N) its transpose per sequence, norms (K, N)."""
    n = poses.shape[1]
    products = np.empty((n, n))
    no_steps = np.empty(0, dtype=np.uint8)
    for p in range(pairs.shape[0]):
        a = pairs[p, 0]
        b = pairs[p, 1]
        np.dot(poses[a], poses_t[b], products)
        out[p] = symmetric1_sweep(products, norms[a], norms[b], window, no_steps, False)


# --------------------------------------------------------------------------------------------
# Python wrappers
# --------------------------------------------------------------------------------------------


def as_pose_sequence(x, name: str = "poses") -> np.ndarray:
    """(N, J, 3) or (N, D) poses as a contiguous float64 (N, D) array, or a ValueError."""
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 3:
        arr = arr.reshape(arr.shape[0], arr.shape[1] * arr.shape[2])
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"{name} must be (N, J, 3) or (N, D) with N, D > 0; got shape {np.shape(x)}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or infinite values")
    return np.ascontiguousarray(arr)


def _prepare(a, b, window):
    x = as_pose_sequence(a, "a")
    y = as_pose_sequence(b, "b")
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"a and b must have the same pose size; got {x.shape[1]} and {y.shape[1]}")
    return x, y, window_code(window, x.shape[0], y.shape[0])


def pose_cost_matrix(a, b) -> np.ndarray:
    """(N, M) local costs ‖a_i − b_j‖² (summed over joints) between two pose sequences."""
    x, y, _ = _prepare(a, b, None)
    out = np.empty((x.shape[0], y.shape[0]))
    squared_cost_matrix(x, row_norms(x), np.ascontiguousarray(y.T), row_norms(y), out)
    return out


def _products(x, y):
    out = np.empty((x.shape[0], y.shape[0]))
    matrix_product(x, np.ascontiguousarray(y.T), out)
    return out


def pose_dtw_distance(a, b, *, window=None) -> float:
    """symmetric1 DTW distance between two pose sequences, squared local cost."""
    x, y, w = _prepare(a, b, window)
    no_steps = np.empty(0, dtype=np.uint8)
    return float(symmetric1_sweep(_products(x, y), row_norms(x), row_norms(y), w, no_steps, False))


def pose_dtw(a, b, *, window=None) -> tuple[float, np.ndarray]:
    """Distance and warping path (P, 2) int64 of (i, j) pairs from (0, 0) to (N−1, M−1)."""
    x, y, w = _prepare(a, b, window)
    dist, path = dtw_path_kernel(x, row_norms(x), np.ascontiguousarray(y.T), row_norms(y), w)
    return float(dist), path


def pairwise_pose_dtw(poses, *, window=None, n_jobs=None) -> np.ndarray:
    """(K, K) symmetric1 distances between K pose sequences of one length, poses (K, N, J, 3)
    or (K, N, D); each pair computed once, pairs spread over the pool's threads."""
    from mocap_studio.kernels.blas_threads import single_threaded_blas
    from mocap_studio.kernels.parallel import parallel_map

    arr = np.asarray(poses, dtype=np.float64)
    if arr.ndim not in (3, 4) or arr.shape[0] == 0:
        raise ValueError(f"poses must be (K, N, J, 3) or (K, N, D); got shape {arr.shape}")
    k, n = arr.shape[:2]
    flat = np.stack([as_pose_sequence(p, f"poses[{i}]") for i, p in enumerate(arr)])
    w = window_code(window, n, n)
    flat_t = np.ascontiguousarray(flat.transpose(0, 2, 1))
    norms = np.stack([row_norms(s) for s in flat])
    pairs = np.array([(a, b) for a in range(k) for b in range(a + 1, k)], dtype=np.int64).reshape(-1, 2)
    out = np.empty(len(pairs))
    chunks = np.array_split(np.arange(len(pairs)), min(len(pairs), 8)) if len(pairs) else []

    def run(idx):
        part = np.empty(len(idx))
        pairwise_distances_kernel(flat, flat_t, norms, pairs[idx], w, part)
        out[idx] = part

    with single_threaded_blas():
        parallel_map(run, chunks, n_jobs)
    dist = np.zeros((k, k))
    dist[pairs[:, 0], pairs[:, 1]] = out
    dist[pairs[:, 1], pairs[:, 0]] = out
    return dist
