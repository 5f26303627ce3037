"""NA-rot's DBA steps (docs/method.md §12) in numba: align every recording to the template, accumulate.

The assignment step aligns each recording to the template under symmetric1 DTW with the summed
squared joint-distance cost (``kernels.pose_dtw``: one matrix product per cost matrix, then the
DP with one step byte per cell), and walks the path once, adding to every template frame i, per
joint, the recording's quaternions aligned to it -- each first brought into the hemisphere of the
template's quaternion at frame i -- and its translation, and counting the pairs. The update
step turns those sums into the next template: per joint the normalised quaternion sum (the
chordal mean), the mean translation.

A product matrix and the step bytes live only while one recording is aligned (per call, not K
at a time): for 500-frame recordings 2.5 MB per thread whatever the group size.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mocap_studio.kernels.pose_dtw import symmetric1_sweep
from mocap_studio.kernels.step_pattern import STEP_HORIZONTAL, STEP_VERTICAL

__all__ = ["accumulate_alignments", "chordal_mean_update"]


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
