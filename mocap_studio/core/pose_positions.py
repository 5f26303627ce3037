"""Pose positions (docs/method.md §13): root-relative joint positions from local joint rotations.

docs/method.md §13 measures every template and recording as poses: §9 forward kinematics with the
reference recording's offsets for all of them, root translation removed. Here that means:

- the points are the skeleton's joints, in skeleton order; End Sites are not joints (they carry
  no rotation of their own, and in some producers' files they coincide with their joint), so
  they take no part in the pose cost, MPJPE or the per-joint figures;
- every joint below the root is placed at its parent plus the parent's world rotation applied to
  its OFFSET in the reference recording. Translation channels are ignored on every joint: the
  suit has them on the root only (its translation, removed by definition); producers that give
  every joint six channels (Bandai Namco) repeat the offsets there, except on the joint that
  carries the body through space (Bandai's ``Hips``), whose movement is root translation in
  all but name and is removed as well;
- the root sits at the origin; its rotation turns the whole body (heading is part of the pose).

For the suit this equals ``kinematics.forward_kinematics`` with the root translation set to zero;
for six-channel skeletons it equals it with every translation channel set to its joint's offset
and the root's to zero (the tests prove both).
"""

from __future__ import annotations

import numpy as np

from mocap_studio.kernels.pose import root_relative_positions_kernel

from .skeleton import Skeleton

__all__ = ["UNIT_TOLERANCE", "check_quaternions", "check_skeleton", "root_relative_positions", "skeleton_arrays"]

UNIT_TOLERANCE = 1e-6  # |‖q‖ − 1| allowed in quaternion inputs


def skeleton_arrays(skeleton: Skeleton) -> tuple[np.ndarray, np.ndarray]:
    """(parents (J,) int64 with -1 for the root, offsets (J, 3)) of a skeleton's joints."""
    parents = np.array([j.parent for j in skeleton.joints], dtype=np.int64)
    return parents, np.ascontiguousarray(skeleton.offsets, dtype=np.float64)


def check_quaternions(quaternions, name: str = "quaternions", joints: int | None = None) -> np.ndarray:
    """The array as contiguous float64 (..., J, 4), or a ValueError naming the problem."""
    q = np.ascontiguousarray(quaternions, dtype=np.float64)
    if q.ndim < 2 or q.shape[-1] != 4:
        raise ValueError(f"{name} must be (..., J, 4) with (w, x, y, z) last; got shape {q.shape}")
    if joints is not None and q.shape[-2] != joints:
        raise ValueError(f"{name} has {q.shape[-2]} joints, the skeleton {joints}")
    if not np.isfinite(q).all():
        raise ValueError(f"{name} contains NaN or infinite values")
    norms = np.sqrt(np.einsum("...i,...i->...", q, q))
    worst = float(np.abs(norms - 1.0).max()) if norms.size else 0.0
    if worst > UNIT_TOLERANCE:
        raise ValueError(f"{name} are not unit quaternions (|‖q‖ − 1| up to {worst:.3g})")
    return q


def check_skeleton(parents, offsets) -> tuple[np.ndarray, np.ndarray]:
    par = np.ascontiguousarray(parents, dtype=np.int64)
    off = np.ascontiguousarray(offsets, dtype=np.float64)
    if par.ndim != 1 or par.size == 0 or off.shape != (par.size, 3):
        raise ValueError(f"need parents (J,) and offsets (J, 3); got {par.shape} and {off.shape}")
    if par[0] != -1 or np.any(par[1:] < 0) or np.any(par[1:] >= np.arange(1, par.size)):
        raise ValueError("parents must list joints parents first, with one root (parent -1) at index 0")
    if not np.isfinite(off).all():
        raise ValueError("offsets contain NaN or infinite values")
    return par, off


def root_relative_positions(quaternions, parents, offsets) -> np.ndarray:
    """Joint positions (..., J, 3) of local joint rotations (..., J, 4), root at the origin.

    quaternions: unit, scalar first (w, x, y, z), each joint's rotation relative to its parent;
    parents, offsets: of the reference recording (``skeleton_arrays``).
    """
    par, off = check_skeleton(parents, offsets)
    q = check_quaternions(quaternions, joints=par.size)
    lead = q.shape[:-2]
    flat = q.reshape(-1, par.size, 4)
    out = np.empty((flat.shape[0], par.size, 3))
    root_relative_positions_kernel(flat, par, off, out)
    return out.reshape(*lead, par.size, 3)
