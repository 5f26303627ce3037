"""Joint rotations as unit quaternions, and back to BVH Euler angles (docs/method.md §12).

Plain functions over arrays. Angles are degrees at this module's edges (as in BVH files) and
radians inside. An Euler order is a joint's rotation axes in file order: "ZYX" means
R = Rz(a0)·Ry(a1)·Rx(a2) with the angles in that column order (docs/method.md §1) — scipy's intrinsic
convention ``Rotation.from_euler("ZYX", angles)``.

- :func:`euler_to_quaternion` composes any axis sequence; :func:`quaternion_to_euler` inverts the
  six Tait–Bryan orders, each frame on the branch nearest the previous one (``kernels/pose``),
  then unwrapped by whole turns for display (Alg. 2's aim) or wrapped for files (§11).
- :func:`rotation_joints` says which joints of a skeleton have a full Tait–Bryan triple; only
  those can be averaged as rotations and written back (the others are averaged per channel as in
  the paper). :func:`joint_quaternions` still gives every joint's rotation, as FK needs it.
- :func:`slerp_resample` time-normalises a track to L frames (source index i·(N−1)/(L−1), slerp
  between the two neighbours), :func:`linear_resample` does the same for translations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels.pose import GIMBAL_LOCK_TOLERANCE, tait_bryan_tracks_kernel
from .angles import wrap
from .quaternions import IDENTITY, make_continuous, normalise, quaternion_multiply
from .recording import Recording
from .skeleton import POSITION_SUFFIXES, ROTATION_SUFFIXES, Skeleton

__all__ = [
    "GIMBAL_LOCK_TOLERANCE",
    "TAIT_BRYAN_ORDERS",
    "JointRotation",
    "axis_quaternion",
    "euler_to_quaternion",
    "is_tait_bryan",
    "joint_quaternions",
    "linear_resample",
    "other_euler_branch",
    "quaternion_to_euler",
    "recording_tracks",
    "rotation_joints",
    "slerp",
    "slerp_resample",
    "template_motion",
    "translation_columns",
]

TAIT_BRYAN_ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
_AXES = "XYZ"
_SLERP_LINEAR_BELOW = 1e-6  # angle (rad) under which slerp's weights are replaced by lerp's


def is_tait_bryan(order: str) -> bool:
    """Three distinct axes, e.g. "ZXY"; "ZXZ" (proper Euler) or fewer channels are not."""
    return len(order) == 3 and set(order) == set(_AXES)


def axis_quaternion(axis: str, radians) -> np.ndarray:
    """Unit quaternions (..., 4) of rotations by ``radians`` about the x, y or z axis."""
    if axis not in _AXES:
        raise ValueError(f"unknown axis {axis!r}")
    half = 0.5 * np.asarray(radians, dtype=np.float64)
    out = np.zeros(half.shape + (4,))
    out[..., 0] = np.cos(half)
    out[..., 1 + _AXES.index(axis)] = np.sin(half)
    return out


def euler_to_quaternion(degrees, order: str) -> np.ndarray:
    """Angles (..., n) in degrees about the axes of ``order`` (n letters, file order) → the unit
    quaternion (..., 4) of R = R_order[0]·R_order[1]·…; any sequence, an empty one is the identity."""
    angles = np.radians(np.asarray(degrees, dtype=np.float64))
    if angles.ndim < 1 or angles.shape[-1] != len(order):
        raise ValueError(f"order {order!r} needs (..., {len(order)}) angles; got {angles.shape}")
    out = np.broadcast_to(IDENTITY, angles.shape[:-1] + (4,)).copy()
    for k, axis in enumerate(order):
        out = quaternion_multiply(out, axis_quaternion(axis, angles[..., k]))
    return out


def other_euler_branch(degrees) -> np.ndarray:
    """(a + 180, 180 − b, c + 180) wrapped into [−180, 180): the other Tait–Bryan solution of the
    same rotation, for every one of the six orders (checked against scipy in the tests)."""
    a = np.asarray(degrees, dtype=np.float64)
    return wrap(np.stack([a[..., 0] + 180.0, 180.0 - a[..., 1], a[..., 2] + 180.0], axis=-1))


def _order_axes(orders, joints: int) -> np.ndarray:
    orders = [orders] * joints if isinstance(orders, str) else list(orders)
    if len(orders) != joints:
        raise ValueError(f"{len(orders)} orders for {joints} joints")
    for order in orders:
        if not is_tait_bryan(order):
            raise ValueError(f"{order!r} is not a Tait–Bryan order (one of {', '.join(TAIT_BRYAN_ORDERS)})")
    return np.array([[_AXES.index(a) for a in order] for order in orders], dtype=np.int64)


def quaternion_to_euler(
    quaternions, orders, *, unwrapped: bool = True, start=None, lock_tolerance: float = GIMBAL_LOCK_TOLERANCE
) -> np.ndarray:
    """Back conversion of tracks (F, J, 4) — or one track (F, 4) — to Euler angles in degrees,
    (F, J, 3) or (F, 3), in each joint's order (a string for all joints, or one per joint).

    Per frame the Tait–Bryan solution nearest the previous frame; the first frame takes
    |middle| ≤ 90°, or with ``start`` — angles (J, 3) or (3,) in degrees, e.g. a source
    recording's first frame, so that channel plots compare like with like — the branch and (when
    unwrapped) the whole turn nearest them. At gimbal lock the undetermined split of the outer
    angles is the one nearest the previous frame (see ``kernels/pose``). ``unwrapped=False``: wrapped into
    [−180, 180), as written to files (§11). ``unwrapped=True`` (the curves for display and
    averaging, in ℝ): then Alg. 2's unwrapping — a whole turn added or taken at every wrap-around —
    with the turn nearest the previous frame instead of Alg. 2's ±120° test. The two agree while
    every step is under 60°; near gimbal lock the outer angles can rightly move up to 90° in one
    frame (the branch choice keeps them within that), where Alg. 2's test misses a wrap-around and
    leaves a jump of ~290°. Signs of q do not matter.
    """
    q = np.asarray(quaternions, dtype=np.float64)
    single = q.ndim == 2
    if single:
        q = q[:, None, :]
    if q.ndim != 3 or q.shape[-1] != 4:
        raise ValueError(f"quaternions must be (frames, joints, 4) or (frames, 4); got {np.shape(quaternions)}")
    axes = _order_axes(orders, q.shape[1])
    begin = np.zeros((q.shape[1], 3)) if start is None else np.asarray(start, dtype=np.float64)
    if begin.shape not in ((3,), (q.shape[1], 3)) or not np.all(np.isfinite(begin)):
        raise ValueError(f"start must be finite angles (3,) or ({q.shape[1]}, 3); got {np.shape(start)}")
    begin = np.broadcast_to(begin, (q.shape[1], 3))
    radians = tait_bryan_tracks_kernel(
        np.ascontiguousarray(q),
        axes,
        float(lock_tolerance),
        np.radians(begin),
        start is not None,
        np.empty(q.shape[:2] + (3,)),
    )
    degrees = wrap(np.degrees(radians))
    if unwrapped:
        degrees = np.unwrap(degrees, period=360.0, axis=0)
        if start is not None:
            degrees += 360.0 * np.round((begin - degrees[0]) / 360.0)
    return degrees[:, 0] if single else degrees


@dataclass(frozen=True)
class JointRotation:
    """How a joint's rotation channels can be handled as one rotation."""

    index: int  # joint index in the skeleton
    name: str
    order: str  # rotation axes in file order ("" when the joint has none)
    columns: tuple[int, ...]  # motion-matrix columns of those channels, in file order
    reason: str | None  # None: a full Tait–Bryan triple; else why it is averaged per channel

    @property
    def tait_bryan(self) -> bool:
        return self.reason is None


def _not_tait_bryan_reason(order: str) -> str | None:
    if is_tait_bryan(order):
        return None
    if not order:
        return "no rotation channels"
    if len(order) < 3:
        return f"{len(order)} rotation channel{'s' if len(order) > 1 else ''} ({order}), not three"
    if len(order) == 3 and order[0] == order[2] and order[0] != order[1]:
        return f"proper Euler order {order} (first and last axis repeated), not Tait–Bryan"
    return f"rotation channels {order} are not three distinct axes"


def rotation_joints(skeleton: Skeleton) -> list[JointRotation]:
    """Every joint of the skeleton with its rotation order, motion columns and, when it is not a
    full Tait–Bryan triple (one or two rotation channels, a repeated axis), the reason."""
    out = []
    for index, (joint, cols) in enumerate(zip(skeleton.joints, skeleton.joint_channel_slices())):
        columns = tuple(cols.start + k for k, c in enumerate(joint.channels) if c in ROTATION_SUFFIXES)
        order = joint.rotation_order
        out.append(JointRotation(index, joint.name, order, columns, _not_tait_bryan_reason(order)))
    return out


def translation_columns(skeleton: Skeleton) -> list[int]:
    """Motion columns of every position channel (the root's; Bandai Namco's files give every
    joint three), in file order: what templates average linearly."""
    return [i for i, name in enumerate(skeleton.channel_names) if name.rsplit(".", 1)[1] in POSITION_SUFFIXES]


def joint_quaternions(skeleton: Skeleton, motion) -> np.ndarray:
    """(frames, J, 4): each joint's rotation channels composed in file order (the identity for a
    joint without any; also joints that are not Tait–Bryan triples, whose rotation FK needs),
    each joint's track made continuous (docs/method.md §12)."""
    motion = np.asarray(motion, dtype=np.float64)
    if motion.ndim != 2 or motion.shape[1] != skeleton.channel_count:
        raise ValueError(f"motion has shape {motion.shape}, expected (frames, {skeleton.channel_count})")
    out = np.empty((motion.shape[0], len(skeleton.joints), 4))
    by_order: dict[str, list[JointRotation]] = {}
    for joint in rotation_joints(skeleton):
        by_order.setdefault(joint.order, []).append(joint)
    for order, joints in by_order.items():  # one vectorised call per distinct order
        columns = np.array([j.columns for j in joints], dtype=np.int64).reshape(len(joints), len(order))
        out[:, [j.index for j in joints]] = euler_to_quaternion(motion[:, columns], order)
    return make_continuous(out, axis=0)


def slerp(p, q, t) -> np.ndarray:
    """Spherical linear interpolation from p (t = 0) to q (t = 1) along the shorter arc (q is
    taken as −q when ⟨p, q⟩ < 0); broadcasts, t (...) against quaternions (..., 4). Below a
    1e-6 rad half-angle the weights are linear ones and the result is renormalised."""
    p, q = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)[..., None]
    dot = np.sum(p * q, axis=-1, keepdims=True)
    q = np.where(dot < 0.0, -q, q)
    dot = np.minimum(np.abs(dot), 1.0)
    theta = np.arccos(dot)
    small = theta < _SLERP_LINEAR_BELOW
    sin_theta = np.where(small, 1.0, np.sin(theta))
    weight_p = np.where(small, 1.0 - t, np.sin((1.0 - t) * theta) / sin_theta)
    weight_q = np.where(small, t, np.sin(t * theta) / sin_theta)
    out = weight_p * p + weight_q * q
    return np.where(small, normalise(out), out)


def _source_positions(source_frames: int, frames: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower neighbour and fraction of source index i·(N−1)/(L−1), i = 0..L−1."""
    if frames < 1 or source_frames < 1:
        raise ValueError(f"cannot resample {source_frames} frames to {frames}")
    if frames == 1 or source_frames == 1:
        return np.zeros(frames, dtype=np.int64), np.zeros(frames)
    position = np.arange(frames) * (source_frames - 1) / (frames - 1)
    lower = np.minimum(np.floor(position).astype(np.int64), source_frames - 2)
    return lower, position - lower


def slerp_resample(track, frames: int) -> np.ndarray:
    """Track (N, ..., 4) → (frames, ..., 4) by slerp between the neighbours of source index
    i·(N−1)/(L−1); integral indices give the source samples (N == L is the identity)."""
    track = np.asarray(track, dtype=np.float64)
    lower, fraction = _source_positions(track.shape[0], frames)
    if track.shape[0] == 1:
        return np.repeat(track, frames, axis=0)
    fraction = fraction.reshape((-1,) + (1,) * (track.ndim - 2))
    return slerp(track[lower], track[lower + 1], np.broadcast_to(fraction, (frames,) + track.shape[1:-1]))


def linear_resample(values, frames: int) -> np.ndarray:
    """Values (N, ...) → (frames, ...) by linear interpolation at source index i·(N−1)/(L−1)."""
    values = np.asarray(values, dtype=np.float64)
    lower, fraction = _source_positions(values.shape[0], frames)
    if values.shape[0] == 1:
        return np.repeat(values, frames, axis=0)
    fraction = fraction.reshape((-1,) + (1,) * (values.ndim - 1))
    return values[lower] * (1.0 - fraction) + values[lower + 1] * fraction


def recording_tracks(recording: Recording, frames: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A recording time-normalised to ``frames`` (default: its own count): joint quaternions
    (frames, J, 4) by slerp, and its translation channels (frames, P) linearly (P may be 0)."""
    frames = recording.frames if frames is None else int(frames)
    quaternions = joint_quaternions(recording.skeleton, recording.motion)
    translations = recording.motion[:, translation_columns(recording.skeleton)]
    return slerp_resample(quaternions, frames), linear_resample(translations, frames)


def template_motion(skeleton: Skeleton, quaternions, translations, fallback=None, start=None) -> np.ndarray:
    """The motion matrix (L, channels) of a rotation-space template: every Tait–Bryan joint's
    channels from its quaternion track (L, J, 4) by :func:`quaternion_to_euler` (unwrapped, Alg. 2:
    the caller wraps at write time), the translation channels from ``translations`` (L, P), and
    every other column (joints averaged per channel) from ``fallback`` (L, channels), which is
    required when the skeleton has such rotation channels. ``start``: a motion row (channels,),
    e.g. the reference recording's first frame, whose branch and turn the angles start nearest."""
    q = np.asarray(quaternions, dtype=np.float64)
    frames = q.shape[0]
    if q.shape != (frames, len(skeleton.joints), 4):
        raise ValueError(f"quaternions must be ({frames}, {len(skeleton.joints)}, 4); got {q.shape}")
    joints = rotation_joints(skeleton)
    per_channel = [j for j in joints if not j.tait_bryan and j.columns]
    if fallback is None and per_channel:
        raise ValueError(f"joint {per_channel[0].name} ({per_channel[0].reason}) needs per-channel fallback values")
    motion = np.zeros((frames, skeleton.channel_count)) if fallback is None else np.array(fallback, dtype=np.float64)
    if motion.shape != (frames, skeleton.channel_count):
        raise ValueError(f"fallback must be ({frames}, {skeleton.channel_count}); got {motion.shape}")
    motion[:, translation_columns(skeleton)] = np.asarray(translations, dtype=np.float64).reshape(frames, -1)
    triples = [j for j in joints if j.tait_bryan]
    if triples:
        columns = np.array([j.columns for j in triples])
        begin = None if start is None else np.asarray(start, dtype=np.float64)[columns]
        motion[:, columns] = quaternion_to_euler(
            q[:, [j.index for j in triples]], [j.order for j in triples], start=begin
        )
    return motion
