"""Root-relative joint positions from local joint quaternions (docs/method.md §9 and §13), in numba.

A joint's world rotation is its parent's times its own; its position is the parent's plus the
parent's world rotation applied to its offset; the root sits at the origin. The rotation matrix
of a quaternion uses s = 2 / |q|^2, so a quaternion and its negative give bit-identical
matrices (every term is a product of two components) and a slightly non-unit one still gives a
rotation.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["quaternion_matrix", "root_relative_positions_kernel"]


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
