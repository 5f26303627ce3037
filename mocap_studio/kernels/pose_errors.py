"""Per-frame 3D errors along a pairing of template and recording frames (docs/method.md §13), in numba.

For every pair (i, j) of a path -- a DTW warping path, or the identity for the plain measure --
and every joint: the distance between the template's and the recording's joint positions and the
geodesic angle between their rotations, 2·atan2(‖vec(q̄_j·q_i)‖, |w(q̄_j·q_i)|) in degrees (the
same as 2·acos|⟨q_i, q_j⟩| for unit quaternions, without acos's lost digits near 0°). Each
template frame gets the mean over its pairs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["frame_errors_kernel"]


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
