"""Forward kinematics (docs/method.md §9), vectorised over frames."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .skeleton import Skeleton


@dataclass(frozen=True)
class Pose:
    """World positions of every joint and End Site over frames.

    ``points`` lists the joints in skeleton order, then the End Sites; ``parents`` gives each
    point's parent point (-1 for the root), so ``(parents[i], i)`` are the bones.
    """

    names: tuple[str, ...]
    parents: np.ndarray  # (P,) int
    positions: np.ndarray  # (frames, P, 3)
    joint_count: int

    @property
    def bones(self) -> np.ndarray:
        child = np.flatnonzero(self.parents >= 0)
        return np.stack([self.parents[child], child], axis=1)


def axis_rotation(axis: str, degrees: np.ndarray) -> np.ndarray:
    """Right-handed rotation matrices (…, 3, 3) about x, y or z."""
    a = np.radians(np.asarray(degrees, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    if axis == "X":
        rows = ((one, zero, zero), (zero, c, -s), (zero, s, c))
    elif axis == "Y":
        rows = ((c, zero, s), (zero, one, zero), (-s, zero, c))
    elif axis == "Z":
        rows = ((c, -s, zero), (s, c, zero), (zero, zero, one))
    else:
        raise ValueError(f"unknown axis {axis!r}")
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def joint_rotations(skeleton: Skeleton, motion: np.ndarray) -> list[np.ndarray]:
    """Local rotation of every joint, (frames, 3, 3): product of its rotation channels in file order."""
    motion = np.asarray(motion, dtype=np.float64)
    frames = motion.shape[0]
    out = []
    for joint, cols in zip(skeleton.joints, skeleton.joint_channel_slices()):
        r = np.broadcast_to(np.eye(3), (frames, 3, 3))
        for k, channel in enumerate(joint.channels):
            if channel[0] == "R":
                r = r @ axis_rotation(channel[1].upper(), motion[:, cols.start + k])
        out.append(r)
    return out


def forward_kinematics(skeleton: Skeleton, motion: np.ndarray) -> Pose:
    """P_j = P_p + R_p·local_j, R_j = R_p·Rot(j); root P = its translation.

    local_j is the joint's translation channels where it has them, else its offset: position
    channels *replace* the offset, as docs/method.md §9 says of the root. Producers that give every joint six
    channels (Bandai Namco's, MotionBuilder exports) write the offset again into them; adding
    the two would double every bone. For the suit the root offset is zero and only the root has
    translation channels, so both readings agree there.
    """
    motion = np.asarray(motion, dtype=np.float64)
    if motion.ndim == 1:
        motion = motion[None, :]
    frames = motion.shape[0]
    rotations = joint_rotations(skeleton, motion)
    slices = skeleton.joint_channel_slices()
    joint_count = len(skeleton.joints)
    site_count = sum(len(j.end_sites) for j in skeleton.joints)
    positions = np.empty((frames, joint_count + site_count, 3))
    world_rot = [None] * joint_count
    names = [j.name for j in skeleton.joints]
    parents = [j.parent for j in skeleton.joints]
    for i, joint in enumerate(skeleton.joints):
        translation = np.zeros((frames, 3))
        has_translation = False
        for k, channel in enumerate(joint.channels):
            if channel[0] == "D":
                translation[:, "xyz".index(channel[1])] = motion[:, slices[i].start + k]
                has_translation = True
        local = translation if has_translation else np.broadcast_to(np.asarray(joint.offset, dtype=float), (frames, 3))
        if joint.parent < 0:
            positions[:, i] = local
            world_rot[i] = rotations[i]
        else:
            p = joint.parent
            positions[:, i] = positions[:, p] + np.einsum("fij,fj->fi", world_rot[p], local)
            world_rot[i] = world_rot[p] @ rotations[i]
    k = joint_count
    for i, joint in enumerate(skeleton.joints):
        for site in joint.end_sites:
            positions[:, k] = positions[:, i] + world_rot[i] @ np.asarray(site)
            names.append(f"{joint.name}.End")
            parents.append(i)
            k += 1
    return Pose(tuple(names), np.asarray(parents, dtype=np.int64), positions, joint_count)
