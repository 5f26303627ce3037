"""Test-only rotation helpers built on scipy's Rotation (the yardstick, never used by the product).

recording_quaternions turns a recording's Euler channels into local joint quaternions
(w, x, y, z): a joint's rotation is its rotation channels composed in file order, which is
scipy's intrinsic (upper-case) sequence of the same axes. Tests that only need inputs
time-normalised use the product's ``rotations.slerp_resample`` (tested by test_rotations).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from mocap_studio.core.kinematics import forward_kinematics
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Skeleton

SHARED_DATA_NOTE = "the shared/ folder beside the repo"


def scipy_to_wxyz(rotation: Rotation) -> np.ndarray:
    xyzw = rotation.as_quat()
    return np.concatenate([xyzw[..., 3:], xyzw[..., :3]], axis=-1)


def wxyz_to_scipy(q: np.ndarray) -> Rotation:
    q = np.asarray(q, dtype=np.float64)
    return Rotation.from_quat(np.concatenate([q[..., 1:], q[..., :1]], axis=-1).reshape(-1, 4))


def motion_quaternions(skeleton: Skeleton, motion: np.ndarray) -> np.ndarray:
    """(frames, J, 4) local joint quaternions of a motion matrix."""
    motion = np.asarray(motion, dtype=np.float64)
    out = np.empty((motion.shape[0], len(skeleton.joints), 4))
    for j, (joint, cols) in enumerate(zip(skeleton.joints, skeleton.joint_channel_slices())):
        idx = [cols.start + k for k, c in enumerate(joint.channels) if c[0] == "R"]
        if not idx:
            out[:, j] = (1.0, 0.0, 0.0, 0.0)
            continue
        rot = Rotation.from_euler(joint.rotation_order, motion[:, idx], degrees=True)
        out[:, j] = scipy_to_wxyz(rot)
    return out


def recording_quaternions(recording: Recording) -> np.ndarray:
    return motion_quaternions(recording.skeleton, recording.motion)


def oracle_positions(skeleton: Skeleton, motion: np.ndarray) -> np.ndarray:
    """§9 FK (the product's Euler path) with the root's translation zeroed and every other
    translation channel set to its joint's offset: (frames, J, 3)."""
    motion = np.array(motion, dtype=np.float64, copy=True)
    for joint, cols in zip(skeleton.joints, skeleton.joint_channel_slices()):
        for k, c in enumerate(joint.channels):
            if c[0] == "D":
                axis = "xyz".index(c[1])
                motion[:, cols.start + k] = 0.0 if joint.parent < 0 else joint.offset[axis]
    return forward_kinematics(skeleton, motion).positions[:, : len(skeleton.joints)]


def random_skeleton(rng, joints: int = 7, six_channels: bool = False) -> Skeleton:
    """A random tree of joints, parents first, with assorted rotation orders."""
    from mocap_studio.core.skeleton import Joint

    orders = ("ZYX", "XYZ", "YZX", "ZXY", "XZY", "YXZ")
    out = []
    for j in range(joints):
        parent = -1 if j == 0 else int(rng.integers(0, j))
        offset = tuple(float(v) for v in rng.normal(0, 10, 3)) if j else (0.0, 0.0, 0.0)
        rot = tuple(f"R{a.lower()}" for a in orders[int(rng.integers(0, 6))])
        pos = ("Dx", "Dy", "Dz") if (j == 0 or six_channels) else ()
        out.append(Joint(f"J{j}", parent, offset, pos + rot))
    return Skeleton(tuple(out))


def random_motion(rng, skeleton: Skeleton, frames: int, spread: float = 180.0) -> np.ndarray:
    motion = rng.uniform(-spread, spread, (frames, skeleton.channel_count))
    for joint, cols in zip(skeleton.joints, skeleton.joint_channel_slices()):
        for k, c in enumerate(joint.channels):
            if c[0] == "D":
                motion[:, cols.start + k] = rng.normal(0, 50, frames)
    return motion
