"""Unit-quaternion algebra over numpy arrays (docs/method.md §12).

Convention (fixed for the whole product): a quaternion is a float64 array ``(..., 4)``, scalar
first ``(w, x, y, z)``; a rotation is a unit quaternion, and q and −q are the same rotation.
``quaternion_multiply(p, q)`` is the Hamilton product, so the rotation matrix of p·q is
M(p)·M(q): composing rotations in the order written, as BVH channels compose (docs/method.md §1).
Every function broadcasts over the leading axes and returns new arrays.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "IDENTITY",
    "align_to_hemisphere",
    "geodesic_angle",
    "make_continuous",
    "normalise",
    "quaternion_conjugate",
    "quaternion_inner",
    "quaternion_multiply",
    "quaternion_to_matrix",
]

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def _as_quaternions(q) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    if q.ndim < 1 or q.shape[-1] != 4:
        raise ValueError(f"quaternions must have shape (..., 4); got {q.shape}")
    return q


def quaternion_multiply(p, q) -> np.ndarray:
    """Hamilton product p·q, broadcast over leading axes: the rotation "p after q" applied to
    vectors, i.e. M(p·q) = M(p)·M(q)."""
    p, q = _as_quaternions(p), _as_quaternions(q)
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ],
        axis=-1,
    )


def quaternion_conjugate(q) -> np.ndarray:
    """(w, −x, −y, −z): the inverse rotation of a unit quaternion."""
    q = _as_quaternions(q)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quaternion_inner(p, q) -> np.ndarray:
    """⟨p, q⟩ over the last axis (broadcast): cos of half the angle between unit p and q, up to sign."""
    return np.sum(_as_quaternions(p) * _as_quaternions(q), axis=-1)


def normalise(q) -> np.ndarray:
    """q / ‖q‖. A zero (or non-finite) quaternion has no direction: ValueError."""
    q = _as_quaternions(q)
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if not np.all(np.isfinite(norm)) or np.any(norm == 0.0):
        raise ValueError("cannot normalise a zero or non-finite quaternion")
    return q / norm


def quaternion_to_matrix(q) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4); M·v rotates column vectors."""
    q = _as_quaternions(q)
    w, x, y, z = np.moveaxis(q, -1, 0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    rows = (
        (1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)),
        (2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)),
        (2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)),
    )
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def make_continuous(q, axis: int = 0) -> np.ndarray:
    """Flip q_t to −q_t wherever ⟨q_t, q_{t−1}⟩ < 0 (with q_{t−1} already flipped), along ``axis``
    (time; not the last axis). The first sample keeps its sign.

    Flipping the earlier sample flips the inner product, so the sign given to q_t is the product
    of the raw neighbour signs up to t: a cumulative product instead of a loop. A neighbour
    product of exactly 0 (rotations 180° apart) counts as non-negative.
    """
    q = _as_quaternions(q)
    time_axis = axis % q.ndim
    if time_axis == q.ndim - 1:
        raise ValueError("the time axis cannot be the quaternion axis")
    track = np.moveaxis(q, time_axis, 0)
    if track.shape[0] < 2:
        return q.copy()
    steps = np.where(np.sum(track[1:] * track[:-1], axis=-1) < 0.0, -1.0, 1.0)
    signs = np.concatenate([np.ones((1,) + steps.shape[1:]), np.cumprod(steps, axis=0)])
    return np.moveaxis(track * signs[..., None], 0, time_axis)


def align_to_hemisphere(q, reference) -> np.ndarray:
    """q with every sample flipped to −q where ⟨q, reference⟩ < 0 (reference broadcasts), so that
    q lies in the reference's hemisphere: the same rotations, averageable component by component."""
    q = _as_quaternions(q)
    sign = np.where(quaternion_inner(q, reference) < 0.0, -1.0, 1.0)
    return q * sign[..., None]


def geodesic_angle(p, q) -> np.ndarray:
    """Angle of the rotation taking q to p, in degrees in [0, 180]: 2·acos|⟨p, q⟩| for unit p, q.

    Computed as 2·atan2(‖vec(q*·p)‖, |w(q*·p)|), which keeps full relative precision for tiny
    angles, where acos of a number near 1 loses half the digits (1e-6° would read as 0).
    """
    relative = quaternion_multiply(quaternion_conjugate(q), p)
    sine = np.linalg.norm(relative[..., 1:], axis=-1)
    return np.degrees(2.0 * np.arctan2(sine, np.abs(relative[..., 0])))
