"""Kernels of poses: a skeleton's frames as joint rotations and root-relative positions
(docs/method.md §9, §12, §13), in stumpy's three layers: the per-frame and per-cell loops, the
kernels over whole sequences, and the validating Python functions of the pose DTW.

The sections: root-relative positions from joint quaternions; the per-frame 3D errors along a
pairing of frames; quaternions to Tait-Bryan angle tracks; the pose DTW (NA-rot, docs/method.md
§12; the 3D measures, §13); NA-rot's DBA steps (alignment sums and the chordal mean update);
the Python functions.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.dtw import (
    STEP_HORIZONTAL,
    STEP_VERTICAL,
    band_rows_on_diagonal,
    symmetric1_step,
    walk_back,
    window_code,
)

__all__ = [
    "GIMBAL_LOCK_TOLERANCE",
    "accumulate_alignments",
    "chordal_mean_update",
    "dtw_path_kernel",
    "frame_errors_kernel",
    "pairwise_pose_dtw",
    "pose_cost_matrix",
    "pose_dtw",
    "pose_dtw_distance",
    "root_relative_positions_kernel",
    "row_norms",
    "tait_bryan_tracks_kernel",
    "window_code",
]


# ---- root-relative positions ---------------------------------------------------------------------
# Root-relative joint positions from local joint quaternions (docs/method.md §9 and §13), in numba.
#
# A joint's world rotation is its parent's times its own; its position is the parent's plus the
# parent's world rotation applied to its offset; the root sits at the origin. The rotation matrix
# of a quaternion uses s = 2 / |q|^2, so a quaternion and its negative give bit-identical
# matrices (every term is a product of two components) and a slightly non-unit one still gives a
# rotation.


@njit(nogil=True, cache=True)
def quaternion_matrix(q, out):
    """out (3, 3) = the rotation matrix of q = (w, x, y, z)."""
    w = q[0]
    x = q[1]
    y = q[2]
    z = q[3]
    s = 2.0 / (w * w + x * x + y * y + z * z)
    out[0, 0] = 1.0 - s * (y * y + z * z)
    out[0, 1] = s * (x * y - w * z)
    out[0, 2] = s * (x * z + w * y)
    out[1, 0] = s * (x * y + w * z)
    out[1, 1] = 1.0 - s * (x * x + z * z)
    out[1, 2] = s * (y * z - w * x)
    out[2, 0] = s * (x * z - w * y)
    out[2, 1] = s * (y * z + w * x)
    out[2, 2] = 1.0 - s * (x * x + y * y)


@njit(nogil=True, cache=True)
def root_relative_positions_kernel(quaternions, parents, offsets, out):
    """quaternions (F, J, 4), parents (J,) listed parents first (root -1), offsets (J, 3)
    -> out (F, J, 3): world positions with the root at the origin."""
    frames = quaternions.shape[0]
    joints = quaternions.shape[1]
    world = np.empty((joints, 3, 3))
    local = np.empty((3, 3))
    for f in range(frames):
        for j in range(joints):
            quaternion_matrix(quaternions[f, j], local)
            p = parents[j]
            if p < 0:
                world[j] = local
                out[f, j, 0] = 0.0
                out[f, j, 1] = 0.0
                out[f, j, 2] = 0.0
                continue
            for a in range(3):
                out[f, j, a] = (
                    out[f, p, a]
                    + world[p, a, 0] * offsets[j, 0]
                    + world[p, a, 1] * offsets[j, 1]
                    + world[p, a, 2] * offsets[j, 2]
                )
                for b in range(3):
                    world[j, a, b] = (
                        world[p, a, 0] * local[0, b] + world[p, a, 1] * local[1, b] + world[p, a, 2] * local[2, b]
                    )


# ---- 3D errors -----------------------------------------------------------------------------------
# Per-frame 3D errors along a pairing of template and recording frames (docs/method.md §13), in numba.
#
# For every pair (i, j) of a path -- a DTW warping path, or the identity for the plain measure --
# and every joint: the distance between the template's and the recording's joint positions and the
# geodesic angle between their rotations, 2·atan2(‖vec(q̄_j·q_i)‖, |w(q̄_j·q_i)|) in degrees (the
# same as 2·acos|⟨q_i, q_j⟩| for unit quaternions, without acos's lost digits near 0°). Each
# template frame gets the mean over its pairs.


@njit(nogil=True, cache=True)
def _geodesic_degrees(a, b):
    """Angle of the rotation between unit quaternions a and b (w, x, y, z), degrees in [0, 180]."""
    w = b[0] * a[0] + b[1] * a[1] + b[2] * a[2] + b[3] * a[3]
    x = b[0] * a[1] - b[1] * a[0] - b[2] * a[3] + b[3] * a[2]
    y = b[0] * a[2] + b[1] * a[3] - b[2] * a[0] - b[3] * a[1]
    z = b[0] * a[3] - b[1] * a[2] + b[2] * a[1] - b[3] * a[0]
    return math.degrees(2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w)))


@njit(nogil=True, cache=True)
def frame_errors_kernel(tpos, tquat, rpos, rquat, path, frame_err, frame_geo):
    """frame_err, frame_geo (L, J) = per template frame the mean over the path's pairs (i, j) of
    ‖tpos[i] − rpos[j]‖ and the geodesic angle of tquat[i], rquat[j], per joint; every frame
    must occur in path (P, 2)."""
    length, joints = frame_err.shape
    counts = np.zeros(length)
    frame_err[:] = 0.0
    frame_geo[:] = 0.0
    for p in range(path.shape[0]):
        i = path[p, 0]
        j = path[p, 1]
        counts[i] += 1.0
        for k in range(joints):
            dx = tpos[i, k, 0] - rpos[j, k, 0]
            dy = tpos[i, k, 1] - rpos[j, k, 1]
            dz = tpos[i, k, 2] - rpos[j, k, 2]
            frame_err[i, k] += math.sqrt(dx * dx + dy * dy + dz * dz)
            frame_geo[i, k] += _geodesic_degrees(tquat[i, k], rquat[j, k])
    for i in range(length):
        for k in range(joints):
            frame_err[i, k] /= counts[i]
            frame_geo[i, k] /= counts[i]


# ---- Tait-Bryan tracks ---------------------------------------------------------------------------
# Unit quaternion → Tait–Bryan angles with branch continuity (docs/method.md §12), one frame after another.
#
# A rotation has two Tait–Bryan solutions, (a, b, c) with |b| ≤ 90° and (a + 180, 180 − b, c + 180);
# a track is written on the one nearest the previous frame (distance: the sum of squared wrapped
# angle differences), so the choice is sequential and runs here, per joint, in a loop over frames.
#
# Angles come from the quaternion's half-angle sums (Bernardes & Viollet 2022, the method scipy
# uses): for the intrinsic order i-j-k of even parity (XYZ, YZX, ZXY) and q = (w, q_i, q_j, q_k),
#     A = w + q_j,  B = q_i + q_k,  C = w − q_j,  D = q_k − q_i,
#     (a + c)/2 = atan2(B, A),  (c − a)/2 = atan2(D, C),  b = 2·atan2(|A, B|, |C, D|) − 90°.
# An odd order i-j-k is the even order k-j-i of the inverse rotation with negated angles, so it is
# solved on the conjugate and mapped back. Unlike the matrix formulas this stays exact in rotation
# up to gimbal lock: near b = +90° the pair (C, D) is tiny and (c − a)/2 loses precision, but its
# weight in the rotation shrinks at the same rate.
#
# Gimbal lock: when |C, D| (b ≈ +90°) or |A, B| (b ≈ −90°) is below ``lock_tolerance`` only a + c
# (resp. c − a) is determined. The split is then the one nearest the previous frame: the
# determined combination is kept and the change needed to reach it is shared equally between a
# and c (the least-squares split). Giving up the undetermined combination moves the rotation by at
# most 2√2·lock_tolerance radians (1e-12 → 1.6e-10°); the default is far above the rounding noise
# (~1e-16) of a quaternion built at exactly ±90°. The first frame takes |b| ≤ 90°, or the branch
# nearest given start angles; at lock it is split as if those (or zeros) were the previous frame.
#
# Axes are 0, 1, 2 for x, y, z; angles are radians, wrapped into [−π, π).


GIMBAL_LOCK_TOLERANCE = 1e-12


@njit(nogil=True, cache=True)
def _wrap(angle):
    out = (angle + math.pi) % (2.0 * math.pi) - math.pi
    if out >= math.pi:  # rounding of the modulo can land on +π
        out -= 2.0 * math.pi
    return out


@njit(nogil=True, cache=True)
def _distance(a, b, c, pa, pb, pc):
    da, db, dc = _wrap(a - pa), _wrap(b - pb), _wrap(c - pc)
    return da * da + db * db + dc * dc


@njit(nogil=True, cache=True)
def _even_order_angles(w, qi, qj, qk, pa, pb, pc, lock_tolerance, choose_branch):
    """(a, b, c) of the even-parity order i-j-k for q = (w, q_i, q_j, q_k): the branch nearest
    (pa, pb, pc) if ``choose_branch``, else |b| ≤ 90°."""
    big_a, big_b = w + qj, qi + qk
    big_c, big_d = w - qj, qk - qi
    norm_sum = math.hypot(big_a, big_b)
    norm_diff = math.hypot(big_c, big_d)
    b = 2.0 * math.atan2(norm_sum, norm_diff) - 0.5 * math.pi
    if norm_diff < lock_tolerance:  # b ≈ +90°: only a + c is known
        step = _wrap(2.0 * math.atan2(big_b, big_a) - pa - pc)
        return _wrap(pa + 0.5 * step), b, _wrap(pc + 0.5 * step)
    if norm_sum < lock_tolerance:  # b ≈ −90°: only c − a is known
        step = _wrap(2.0 * math.atan2(big_d, big_c) - (pc - pa))
        return _wrap(pa - 0.5 * step), b, _wrap(pc + 0.5 * step)
    half_sum = math.atan2(big_b, big_a)
    half_diff = math.atan2(big_d, big_c)
    a, c = _wrap(half_sum - half_diff), _wrap(half_sum + half_diff)
    if not choose_branch:
        return a, b, c
    other_a, other_b, other_c = _wrap(a + math.pi), _wrap(math.pi - b), _wrap(c + math.pi)
    if _distance(other_a, other_b, other_c, pa, pb, pc) < _distance(a, b, c, pa, pb, pc):
        return other_a, other_b, other_c
    return a, b, c


@njit(nogil=True, cache=True)
def _is_even(i, j, k):
    return (j - i) % 3 == 1 and (k - j) % 3 == 1


@njit(nogil=True, cache=True)
def tait_bryan_tracks_kernel(q, axes, lock_tolerance, start, use_start, out):
    """q (F, J, 4) unit quaternions, axes (J, 3) the intrinsic order of each joint; fills
    out (F, J, 3) with the angles in that order, each frame on the branch nearest the previous.
    With ``use_start`` the first frame too is on the branch nearest start (J, 3)."""
    frames, joints = q.shape[0], q.shape[1]
    for joint in range(joints):
        i, j, k = axes[joint, 0], axes[joint, 1], axes[joint, 2]
        even = _is_even(i, j, k)
        # the previous frame, in the even order's angles
        if even:
            pa, pb, pc = start[joint, 0], start[joint, 1], start[joint, 2]
        else:
            pa, pb, pc = -start[joint, 2], -start[joint, 1], -start[joint, 0]
        for f in range(frames):
            if even:
                qi, qj, qk = q[f, joint, 1 + i], q[f, joint, 1 + j], q[f, joint, 1 + k]
            else:  # the conjugate in the reversed order k-j-i, whose angles are (−c, −b, −a)
                qi, qj, qk = -q[f, joint, 1 + k], -q[f, joint, 1 + j], -q[f, joint, 1 + i]
            pa, pb, pc = _even_order_angles(q[f, joint, 0], qi, qj, qk, pa, pb, pc, lock_tolerance, use_start or f > 0)
            if even:
                out[f, joint, 0], out[f, joint, 1], out[f, joint, 2] = pa, pb, pc
            else:
                out[f, joint, 0], out[f, joint, 1], out[f, joint, 2] = _wrap(-pc), _wrap(-pb), _wrap(-pa)
    return out


# ---- pose DTW ------------------------------------------------------------------------------------
# DTW between pose sequences (docs/method.md §12 NA-rot and §13 alignment).
#
# A pose is one frame's root-relative joint positions flattened to a vector (J·3). Local cost
# between two poses = the sum over joints of squared distances = ‖a − b‖². A whole cost matrix
# is one matrix product: ‖a_i‖² + ‖b_j‖² − 2·a_i·b_j, with negative round-off clamped to 0 (the
# product is the floor of the work; the DP over the matrix costs about as much again).
#
# Step pattern ``symmetric1`` (dtw-python naming): every step (diagonal, horizontal, vertical)
# adds the local cost once; g(0, 0) = c(0, 0); distance = g(N−1, M−1). Ties between the
# candidates g(i−1, j−1) + c, g(i, j−1) + c, g(i−1, j) + c go to the first of them in that order,
# as in dtw-python, and the path is backtracked from the step chosen at fill time, so paths equal
# dtw-python's. Optional Sakoe–Chiba band: cells with |i − j| ≤ window. Kernels are ``nogil``.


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


# ---- NA-rot's DBA steps --------------------------------------------------------------------------
# NA-rot's DBA steps (docs/method.md §12) in numba: align every recording to the template, accumulate.
#
# The assignment step aligns each recording to the template under symmetric1 DTW with the summed
# squared joint-distance cost (the pose DTW above: one matrix product per cost matrix, then the
# DP with one step byte per cell), and walks the path once, adding to every template frame i, per
# joint, the recording's quaternions aligned to it -- each first brought into the hemisphere of the
# template's quaternion at frame i -- and its translation, and counting the pairs. The update
# step turns those sums into the next template: per joint the normalised quaternion sum (the
# chordal mean), the mean translation.
#
# A product matrix and the step bytes live only while one recording is aligned (per call, not K
# at a time): for 500-frame recordings 2.5 MB per thread whatever the group size.


@njit(nogil=True, cache=True)
def _add_aligned(qsum, tsum, counts, i, template, quats, trans):
    """Add one recording frame (quats (J, 4), trans (T,)) to template frame i."""
    for j in range(quats.shape[0]):
        d = (
            quats[j, 0] * template[j, 0]
            + quats[j, 1] * template[j, 1]
            + quats[j, 2] * template[j, 2]
            + quats[j, 3] * template[j, 3]
        )
        s = -1.0 if d < 0.0 else 1.0
        for c in range(4):
            qsum[i, j, c] += s * quats[j, c]
    for c in range(trans.shape[0]):
        tsum[i, c] += trans[c]
    counts[i] += 1.0


@njit(nogil=True, cache=True)
def accumulate_alignments(
    tpos,
    tpos_sq,
    tquat,
    rec_pos_t,
    rec_sq,
    rec_quat,
    rec_trans,
    first,
    last,
    window,
    qsum,
    tsum,
    counts,
    distances,
):
    """Recordings first..last-1 against the template: distances[k] = their symmetric1 distance;
    qsum (L, J, 4), tsum (L, T), counts (L,) receive the aligned samples (added to).

    tpos (L, D) template poses and tpos_sq their squared norms; rec_pos_t (K, D, N) each
    recording's poses transposed, rec_sq (K, N); rec_quat (K, N, J, 4); rec_trans (K, N, T)."""
    n_t = tpos.shape[0]
    n_r = rec_pos_t.shape[2]
    products = np.empty((n_t, n_r))
    steps = np.empty((n_t + n_r - 1) * n_t, dtype=np.uint8)
    for k in range(first, last):
        np.dot(tpos, rec_pos_t[k], products)
        distances[k] = symmetric1_sweep(products, tpos_sq, rec_sq[k], window, steps, True)
        i = n_t - 1
        j = n_r - 1
        while True:
            _add_aligned(qsum, tsum, counts, i, tquat[i], rec_quat[k, j], rec_trans[k, j])
            if i == 0 and j == 0:
                break
            step = steps[(i + j) * n_t + i]
            if step != STEP_HORIZONTAL:
                i -= 1
            if step != STEP_VERTICAL:
                j -= 1


@njit(nogil=True, cache=True)
def chordal_mean_update(qsum, tsum, counts, previous, out_quat, out_trans):
    """out_quat (L, J, 4) = qsum normalised (previous where the sum vanishes);
    out_trans (L, T) = tsum / counts."""
    for i in range(qsum.shape[0]):
        for j in range(qsum.shape[1]):
            n2 = 0.0
            for c in range(4):
                n2 += qsum[i, j, c] * qsum[i, j, c]
            if n2 > 1e-24:
                inv = 1.0 / np.sqrt(n2)
                for c in range(4):
                    out_quat[i, j, c] = qsum[i, j, c] * inv
            else:
                for c in range(4):
                    out_quat[i, j, c] = previous[i, j, c]
        for c in range(tsum.shape[1]):
            out_trans[i, c] = tsum[i, c] / counts[i]


# ---- the validating Python functions -------------------------------------------------------------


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
