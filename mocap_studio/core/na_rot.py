"""NA-rot: DTW barycenter averaging of whole poses in rotation space (docs/method.md §12).

One sample is a whole pose and one warping path serves the whole body. Local cost between two
poses: the sum over joints of squared distances between their root-relative joint positions
(``pose_positions``: the reference recording's offsets for every recording); symmetric1 steps.
Start from the medoid under the same DTW (K > ``medoid_sample``: the medoid of a seeded random
sample of that many recordings, reported). Update: each template frame becomes, per joint, the
chordal mean of the quaternions aligned to it (normalised sum, each brought into the
hemisphere of the template's quaternion at that frame) and the translation the mean of the
aligned translations. Stop when the total cost (sum of the recordings' DTW distances to the
template) falls by less than ``tol`` relative -- a rise included -- or after ``max_iter``
updates; the best template seen is returned.

Why "the best seen": the chordal mean averages rotations, not positions, so for fixed paths it
does not minimise the position cost, and an update can raise the total cost (a test shows one).
The costs of the templates the loop moves through fall strictly until the one that ends it.

Lengths: the recordings come time-normalised to the template's length L (slerp, as for
LA-rot). Resampling to the longest recording only interpolates between neighbouring frames,
never drops one; each recording then weighs the same in every template frame's mean (at their
own lengths a longer recording would contribute more samples per frame); the medoid is a
recording of length L as it is; and NA-rot, LA-rot and the plain 3D measures share one time
normalisation.

Output sign: per joint the template track is continuous with w ≥ 0 at its first frame (as
LA-rot's). The result does not depend on the signs of the input quaternions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mocap_studio.kernels.blas_threads import single_threaded_blas
from mocap_studio.kernels.parallel import parallel_map
from mocap_studio.kernels.pose import (
    accumulate_alignments,
    chordal_mean_update,
    pairwise_pose_dtw,
    root_relative_positions_kernel,
    row_norms,
    window_code,
)

from .pose_positions import check_quaternions, check_skeleton, skeleton_arrays
from .quaternions import make_continuous

__all__ = ["NaRotResult", "na_rot_average", "na_rot_recordings", "pose_medoid"]

_CHUNKS = 8  # recordings are aligned in this many blocks (fixed, so results do not depend on cores)


@dataclass(frozen=True)
class NaRotResult:
    quaternions: np.ndarray  # (L, J, 4) template, local joint rotations (w, x, y, z)
    translations: np.ndarray | None  # (L, T) template translation channels (None if none were given)
    cost: float  # total symmetric1 DTW distance of the recordings to the returned template
    costs: np.ndarray  # (iterations + 1,) total cost of the medoid, then of each update
    iterations: int  # updates made
    medoid: int  # index of the recording the averaging started from
    medoid_sampled: bool  # True when the medoid was taken among a random sample

    @property
    def best_iteration(self) -> int:
        """Which entry of ``costs`` the returned template has (0: the medoid itself)."""
        return int(np.argmin(self.costs))


def pose_medoid(poses, *, window=None, sample: int = 30, seed: int = 0, n_jobs=None) -> tuple[int, bool]:
    """(index, sampled): the pose sequence with the smallest sum of symmetric1 DTW distances to
    the others; poses (K, L, J, 3). With K > sample, the medoid of a random ``sample`` of them
    (numpy's default_rng(seed)), distances within the sample only. Ties: the lowest index."""
    k = len(poses)
    if sample < 1:
        raise ValueError(f"medoid sample must be >= 1; got {sample}")
    chosen = np.arange(k)
    sampled = k > sample
    if sampled:
        chosen = np.sort(np.random.default_rng(seed).choice(k, size=sample, replace=False))
    dist = pairwise_pose_dtw(np.asarray(poses)[chosen], window=window, n_jobs=n_jobs)
    return int(chosen[int(np.argmin(dist.sum(axis=1)))]), sampled


class _Group:
    """The recordings as the kernels read them, and the two DBA steps over them."""

    def __init__(self, quaternions, translations, parents, offsets, window, n_jobs):
        self.quats = quaternions
        self.trans = translations
        self.parents, self.offsets = parents, offsets
        k, length = quaternions.shape[:2]
        poses = self.positions(quaternions.reshape(k * length, -1, 4)).reshape(k, length, -1)
        self.medoid_poses = poses  # (K, L, D), dropped once the medoid is known
        self.poses_t = np.ascontiguousarray(poses.transpose(0, 2, 1))  # (K, D, L): the kernels' layout
        self.norms = np.stack([row_norms(p) for p in poses])
        self.window = window
        self.n_jobs = n_jobs
        bounds = np.linspace(0, k, min(k, _CHUNKS) + 1).astype(np.int64)
        self.blocks = list(zip(bounds[:-1], bounds[1:]))

    def positions(self, quats):
        out = np.empty((quats.shape[0], quats.shape[1], 3))
        root_relative_positions_kernel(quats, self.parents, self.offsets, out)
        return out

    def assign(self, template):
        """Total cost of the template and the sums its update needs."""
        length, joints = template.shape[:2]
        tpos = self.positions(template).reshape(length, -1)
        tsq = row_norms(tpos)
        distances = np.empty(len(self.quats))

        def run(block):
            qsum = np.zeros((length, joints, 4))
            tsum = np.zeros((length, self.trans.shape[2]))
            counts = np.zeros(length)
            accumulate_alignments(
                tpos,
                tsq,
                template,
                self.poses_t,
                self.norms,
                self.quats,
                self.trans,
                block[0],
                block[1],
                self.window,
                qsum,
                tsum,
                counts,
                distances,
            )
            return qsum, tsum, counts

        parts = parallel_map(run, self.blocks, self.n_jobs)
        sums = parts[0]
        for part in parts[1:]:  # in block order: the same sums on any number of cores
            for total, add in zip(sums, part):
                total += add
        return float(distances.sum()), sums

    @staticmethod
    def update(template, sums):
        quats = np.empty_like(template)
        trans = np.empty((template.shape[0], sums[1].shape[1]))
        chordal_mean_update(*sums, template, quats, trans)
        return quats, trans


def _check_inputs(quaternions, translations, parents, offsets):
    par, off = check_skeleton(parents, offsets)
    q = check_quaternions(quaternions, joints=par.size)
    if q.ndim != 4 or q.shape[0] < 1 or q.shape[1] < 1:
        raise ValueError(f"quaternions must be (K, L, J, 4), time-normalised to one length L; got {q.shape}")
    k, length = q.shape[:2]
    if translations is None:
        translations = np.zeros((k, length, 0))
    t = np.ascontiguousarray(translations, dtype=np.float64)
    if t.ndim != 3 or t.shape[:2] != (k, length):
        raise ValueError(f"translations must be (K, L, T) = ({k}, {length}, T); got {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("translations contain NaN or infinite values")
    return q, t, par, off


def _iterate(group, template, trans, max_iter, tol):
    """DBA updates from the start; (best (template, translation, cost), every cost)."""
    cost, sums = group.assign(template)
    costs, best = [cost], (template, trans, cost)
    for _ in range(max_iter):
        template, trans = group.update(template, sums)
        new_cost, sums = group.assign(template)
        costs.append(new_cost)
        if new_cost < best[2]:
            best = (template, trans, new_cost)
        if cost - new_cost <= tol * cost:
            break
        cost = new_cost
    return best, costs


def na_rot_average(
    quaternions,
    translations,
    parents,
    offsets,
    *,
    max_iter: int = 50,
    tol: float = 1e-5,
    window=None,
    medoid_sample: int = 30,
    seed: int = 0,
    n_jobs=None,
) -> NaRotResult:
    """NA-rot template of a group (docs/method.md §12).

    quaternions (K, L, J, 4): every recording's local joint rotations, unit, (w, x, y, z), any
    signs, time-normalised to L frames; translations (K, L, T): the translation channels to
    average (the suit's root, T = 3; Bandai Namco's 66), or None; parents (J,), offsets (J, 3): the reference recording's
    (``pose_positions.skeleton_arrays``). window: Sakoe–Chiba half-width or None.
    """
    q, t, par, off = _check_inputs(quaternions, translations, parents, offsets)
    if int(max_iter) < 0 or not tol >= 0:
        raise ValueError("max_iter must be >= 0 and tol >= 0")
    w = window_code(window, q.shape[1], q.shape[1])
    with single_threaded_blas():
        group = _Group(q, t, par, off, w, n_jobs)
        medoid, sampled = pose_medoid(group.medoid_poses, window=window, sample=medoid_sample, seed=seed, n_jobs=n_jobs)
        group.medoid_poses = None
        best, costs = _iterate(group, q[medoid].copy(), t[medoid].copy(), int(max_iter), float(tol))
    quats = make_continuous(best[0], axis=0)  # one sign per track, as LA-rot's: w ≥ 0 at frame 0
    quats *= np.where(quats[0, :, 0] < 0.0, -1.0, 1.0)[None, :, None]
    averaged_translations = None if translations is None else best[1]
    return NaRotResult(quats, averaged_translations, best[2], np.array(costs), len(costs) - 1, medoid, sampled)


def na_rot_recordings(recordings, **options) -> NaRotResult:
    """NA-rot of recordings of one skeleton: time-normalised as for LA-rot
    (``la_rot.la_rot_inputs``: slerp to the longest recording's frame count, every translation
    channel linearly), with the first recording's offsets (the group's skeleton, docs/method.md §1).
    Options as :func:`na_rot_average`; translations None when the skeleton has none."""
    from .la_rot import la_rot_inputs

    quaternions, translations = la_rot_inputs(recordings)
    parents, offsets = skeleton_arrays(recordings[0].skeleton)
    return na_rot_average(quaternions, translations if translations.shape[-1] else None, parents, offsets, **options)
