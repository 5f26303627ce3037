"""Deliberately naive references for the pose kernels: slow, written from docs/method.md §12/§13's words.

Positions through scipy's rotation matrices, the local cost through scipy's cdist, DTW as a
Python double loop, and NA-rot as the loop docs/method.md §12 describes, over Python lists.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import cdist

from support.rotation_support import wxyz_to_scipy


def naive_symmetric1(cost, window=None):
    """O(NM) DP from the definition: every step adds c(i, j) once; ties go to the diagonal,
    then (i, j−1), then (i−1, j); path from the steps chosen."""
    n, m = cost.shape
    g = np.full((n, m), np.inf)
    came = {}
    for i in range(n):
        for j in range(m):
            if window is not None and abs(i - j) > window:
                continue
            if i == 0 and j == 0:
                g[0, 0] = cost[0, 0]
                continue
            best, step = np.inf, None
            for di, dj in ((1, 1), (0, 1), (1, 0)):
                if i - di >= 0 and j - dj >= 0 and g[i - di, j - dj] + cost[i, j] < best:
                    best, step = g[i - di, j - dj] + cost[i, j], (i - di, j - dj)
            g[i, j] = best
            came[i, j] = step
    path = [(n - 1, m - 1)]
    while path[-1] != (0, 0):
        path.append(came[path[-1]])
    return g[n - 1, m - 1], np.array(path[::-1])


def scipy_positions(q, parents, offsets):
    """(F, J, 3) root-relative positions of (F, J, 4) local quaternions, joint by joint."""
    frames, joints = q.shape[:2]
    world = [None] * joints
    pos = np.zeros((frames, joints, 3))
    for j in range(joints):
        local = wxyz_to_scipy(q[:, j]).as_matrix()
        p = parents[j]
        if p < 0:
            world[j] = local
            continue
        pos[:, j] = pos[:, p] + np.einsum("fab,b->fa", world[p], offsets[j])
        world[j] = world[p] @ local
    return pos


def naive_alignment(template_pos, recording_pos, window=None):
    flat = lambda x: x.reshape(len(x), -1)
    return naive_symmetric1(cdist(flat(template_pos), flat(recording_pos), "sqeuclidean"), window)


def naive_medoid(positions, window=None, sample=30, seed=0):
    chosen = np.arange(len(positions))
    if len(positions) > sample:
        chosen = np.sort(np.random.default_rng(seed).choice(len(positions), size=sample, replace=False))
    sums = [sum(naive_alignment(positions[a], positions[b], window)[0] for b in chosen if b != a) for a in chosen]
    return int(chosen[int(np.argmin(sums))])


def naive_na_rot(quaternions, translations, parents, offsets, *, max_iter=50, tol=1e-5, window=None):
    """docs/method.md §12 NA-rot, literally: (template, translation, costs, medoid), the best template."""
    positions = [scipy_positions(q, parents, offsets) for q in quaternions]
    medoid = naive_medoid(positions, window)
    template, trans = quaternions[medoid].copy(), translations[medoid].copy()
    history = []
    for _ in range(max_iter + 1):
        tpos = scipy_positions(template, parents, offsets)
        qsum, tsum, count = np.zeros_like(template), np.zeros_like(trans), np.zeros(len(template))
        cost = 0.0
        for q, t, pos in zip(quaternions, translations, positions):
            dist, path = naive_alignment(tpos, pos, window)
            cost += dist
            for i, j in path:
                for joint in range(q.shape[1]):
                    sign = 1.0 if np.dot(q[j, joint], template[i, joint]) >= 0 else -1.0
                    qsum[i, joint] += sign * q[j, joint]
                tsum[i] += t[j]
                count[i] += 1
        history.append((cost, template, trans))
        if len(history) > 1 and history[-2][0] - cost <= tol * history[-2][0]:
            break
        if len(history) == max_iter + 1:
            break
        template = qsum / np.linalg.norm(qsum, axis=-1, keepdims=True)
        trans = tsum / count[:, None]
    costs = np.array([h[0] for h in history])
    best = history[int(np.argmin(costs))]
    return best[1], best[2], costs, medoid
