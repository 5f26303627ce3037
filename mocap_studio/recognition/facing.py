"""Turn a recording to face a fixed direction and start at the origin, before it is averaged.

Features measured in the pelvis's heading frame (:mod:`.heading`) do not care which wall the
athlete faces, but a template is an average of Euler channels, and averaging the body's
orientation over repetitions that face different walls gives a body that faces nowhere and, for
most channel orders, leans. So before the recordings of a class are averaged, each is turned
about the vertical so that its pelvis faces the same way in its first frame, and moved so that it
starts above the origin. The turn is applied to the *mover*: the first joint whose channels
change (the suit's root ``Hips``; Bandai Namco's ``Hips`` below a still ``joint_Root``), whose
ancestors are then one fixed transform A:

    world rotation  A_R · L(t)  becomes  T · A_R · L(t),   so  L'(t) = A_Rᵀ · T · A_R · L(t);
    world position  P(t)        becomes  T · (P(t) − P₀ₕ),  so  t'(t) = A_Rᵀ · (P'(t) − A_P),

with T the turn about up and P₀ₕ the horizontal part of the first position. L' is written back as
Euler angles in the joint's own channel order, each channel unwrapped over time.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..core.kinematics import axis_rotation, forward_kinematics
from ..core.recording import Recording
from ..core.skeleton import POSITION_SUFFIXES, ROTATION_SUFFIXES, Skeleton
from .heading import HEADING_ROLES, heading_frames, up_axis
from .roles import RoleMap


def turn_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix of ``angle`` radians about the unit vector ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def canonical_forward(up: np.ndarray) -> np.ndarray:
    """The horizontal world axis every recording is turned to face: Z for a Y-up file, X for Z-up."""
    return np.roll(np.abs(up), 1)


def mover_index(recording: Recording) -> int | None:
    """The first joint (skeleton order, so parents first) whose channels change over time."""
    slices = recording.skeleton.joint_channel_slices()
    motion = recording.motion
    for i, cols in enumerate(slices):
        if cols.stop > cols.start and np.ptp(motion[:, cols], axis=0).max() > 0:
            return i
    return None


def _tait_bryan_order(skeleton: Skeleton, i: int) -> str | None:
    order = skeleton.joints[i].rotation_order
    return order if len(order) == 3 and len(set(order)) == 3 else None


def _local_rotation(recording: Recording, i: int, frames=slice(None)) -> np.ndarray:
    """(F, 3, 3) rotation of joint i's own channels, composed in file order (docs/method.md §1)."""
    joint = recording.skeleton.joints[i]
    start = recording.skeleton.joint_channel_slices()[i].start
    motion = recording.motion[frames]
    rotation = np.broadcast_to(np.eye(3), (len(motion), 3, 3))
    for k, channel in enumerate(joint.channels):
        if channel in ROTATION_SUFFIXES:
            rotation = rotation @ axis_rotation(channel[1].upper(), motion[:, start + k])
    return rotation


def _parent_rotation(recording: Recording, i: int) -> np.ndarray:
    """World rotation of joint i's parent at frame 0 (its ancestors do not move)."""
    skeleton = recording.skeleton
    rotation, j = np.eye(3), skeleton.joints[i].parent
    while j >= 0:
        rotation = _local_rotation(recording, j, slice(0, 1))[0] @ rotation
        j = skeleton.joints[j].parent
    return rotation


def face_forward(recording: Recording, roles: RoleMap) -> Recording:
    """The recording turned about up to face :func:`canonical_forward` in its first frame and
    moved to start above the origin; unchanged where its mover has no full Tait–Bryan rotation."""
    mover = mover_index(recording)
    if mover is None or _tait_bryan_order(recording.skeleton, mover) is None:
        return recording
    pose = forward_kinematics(recording.skeleton, recording.motion)
    index = {name: i for i, name in enumerate(pose.names[: pose.joint_count])}
    points = {role: pose.positions[:, index[roles.joints[role]]] for role in HEADING_ROLES}
    up = up_axis(points)
    forward = heading_frames({role: p[:1] for role, p in points.items()}, up)[0, 1]
    target = canonical_forward(up)
    turn = turn_about(up, float(np.arctan2(np.cross(forward, target) @ up, forward @ target)))
    return recording.with_motion(_turned_motion(recording, mover, turn, up, pose.positions))


def _turned_motion(
    recording: Recording, mover: int, turn: np.ndarray, up: np.ndarray, positions: np.ndarray
) -> np.ndarray:
    from scipy.spatial.transform import Rotation  # here: only heading-frame templates need it

    skeleton = recording.skeleton
    joint = skeleton.joints[mover]
    cols = skeleton.joint_channel_slices()[mover]
    parent_rotation = _parent_rotation(recording, mover)
    parent = joint.parent
    parent_position = positions[0, parent] if parent >= 0 else np.zeros(3)
    motion = recording.motion.copy()
    turned = parent_rotation.T @ turn @ parent_rotation @ _local_rotation(recording, mover)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gimbal lock: scipy picks one of the equal solutions
        angles = Rotation.from_matrix(turned).as_euler(joint.rotation_order, degrees=True)
    angles = np.degrees(np.unwrap(np.radians(angles), axis=0))
    rotation_columns = [cols.start + k for k, c in enumerate(joint.channels) if c in ROTATION_SUFFIXES]
    motion[:, rotation_columns] = angles
    if sum(c in POSITION_SUFFIXES for c in joint.channels) == 3:
        position = positions[:, mover]
        start = position[0] - (position[0] @ up) * up
        moved = (position - start) @ turn.T
        local_position = (moved - parent_position) @ parent_rotation  # A_Rᵀ·(P' − A_P), row-wise
        for k, c in enumerate(joint.channels):
            if c in POSITION_SUFFIXES:
                motion[:, cols.start + k] = local_position[:, "xyz".index(c[1])]
    return motion
