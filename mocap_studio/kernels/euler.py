"""Unit quaternion → Tait–Bryan angles with branch continuity (docs/method.md §12), one frame after another.

A rotation has two Tait–Bryan solutions, (a, b, c) with |b| ≤ 90° and (a + 180, 180 − b, c + 180);
a track is written on the one nearest the previous frame (distance: the sum of squared wrapped
angle differences), so the choice is sequential and runs here, per joint, in a loop over frames.

Angles come from the quaternion's half-angle sums (Bernardes & Viollet 2022, the method scipy
uses): for the intrinsic order i-j-k of even parity (XYZ, YZX, ZXY) and q = (w, q_i, q_j, q_k),
    A = w + q_j,  B = q_i + q_k,  C = w − q_j,  D = q_k − q_i,
    (a + c)/2 = atan2(B, A),  (c − a)/2 = atan2(D, C),  b = 2·atan2(|A, B|, |C, D|) − 90°.
An odd order i-j-k is the even order k-j-i of the inverse rotation with negated angles, so it is
solved on the conjugate and mapped back. Unlike the matrix formulas this stays exact in rotation
up to gimbal lock: near b = +90° the pair (C, D) is tiny and (c − a)/2 loses precision, but its
weight in the rotation shrinks at the same rate.

Gimbal lock: when |C, D| (b ≈ +90°) or |A, B| (b ≈ −90°) is below ``lock_tolerance`` only a + c
(resp. c − a) is determined. The split is then the one nearest the previous frame: the
determined combination is kept and the change needed to reach it is shared equally between a
and c (the least-squares split). Giving up the undetermined combination moves the rotation by at
most 2√2·lock_tolerance radians (1e-12 → 1.6e-10°); the default is far above the rounding noise
(~1e-16) of a quaternion built at exactly ±90°. The first frame takes |b| ≤ 90°, or the branch
nearest given start angles; at lock it is split as if those (or zeros) were the previous frame.

Axes are 0, 1, 2 for x, y, z; angles are radians, wrapped into [−π, π).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["GIMBAL_LOCK_TOLERANCE", "tait_bryan_tracks_kernel"]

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
