"""What the cutter sees of a take: whole-body pose features and whole-body speed, per frame.

- **Pose features**: every joint's position relative to the pelvis, written in the pelvis's own
  frame (docs/method.md §13's root-relative positions, with the pelvis's rotation taken out too).
  The pelvis is the first joint that branches (legs and spine): the root of the suit's skeleton,
  Bandai Namco's ``Hips`` below a static ``joint_Root``. Taking its rotation out makes a kick the
  same features whichever wall the athlete faces, which a kata needs (it turns), and leaves
  every limb's movement relative to the trunk. Lengths in the file's units.
- **Whole-body speed**: the sum over joints of the speed of §13's root-relative positions (units
  per second), smoothed by a Gaussian; it keeps the pelvis's own turning, which is movement too.
- **The search rate**: the features averaged over blocks of ``factor`` frames (what the search
  for repetitions works on, ~25 Hz); boundaries are settled at the full rate afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from ..pose_positions import root_relative_positions, skeleton_arrays
from ..quaternions import quaternion_multiply, quaternion_to_matrix
from ..recording import Recording
from ..rotations import joint_quaternions
from ..skeleton import Skeleton

__all__ = ["TakeSignals", "pelvis_index", "reduce_rate", "search_factor", "take_signals"]


@dataclass(frozen=True)
class TakeSignals:
    features: np.ndarray  # (n, J·3) pelvis-frame joint positions
    speed: np.ndarray  # (n,) smoothed whole-body speed, file units per second
    frame_time: float

    @property
    def frames(self) -> int:
        return len(self.features)

    @property
    def joints(self) -> int:
        return self.features.shape[1] // 3


def pelvis_index(skeleton: Skeleton) -> int:
    """The first joint with two or more children (the root when none has)."""
    children = np.bincount([j.parent for j in skeleton.joints[1:]], minlength=len(skeleton.joints))
    branching = np.flatnonzero(children >= 2)
    return int(branching[0]) if branching.size else 0


def _chain(skeleton: Skeleton, joint: int) -> list[int]:
    out = [joint]
    while skeleton.joints[out[-1]].parent >= 0:
        out.append(skeleton.joints[out[-1]].parent)
    return out[::-1]  # root first


def take_signals(recording: Recording, speed_smoothing: float) -> TakeSignals:
    """Pose features and whole-body speed (module docstring); ``speed_smoothing``: the
    Gaussian's standard deviation in seconds."""
    skeleton = recording.skeleton
    quaternions = joint_quaternions(skeleton, recording.motion)
    parents, offsets = skeleton_arrays(skeleton)
    positions = root_relative_positions(quaternions, parents, offsets)  # (n, J, 3), §13
    pelvis = pelvis_index(skeleton)
    turn = quaternions[:, 0]
    for joint in _chain(skeleton, pelvis)[1:]:
        turn = quaternion_multiply(turn, quaternions[:, joint])
    to_pelvis = np.swapaxes(quaternion_to_matrix(turn), 1, 2)  # the inverse of the pelvis's world rotation
    local = np.einsum("nij,nkj->nki", to_pelvis, positions - positions[:, pelvis : pelvis + 1])
    dt = recording.frame_time
    if len(positions) > 1:
        step = np.linalg.norm(np.diff(positions, axis=0), axis=2).sum(axis=1) / dt
        speed = np.concatenate([step[:1], 0.5 * (step[1:] + step[:-1]), step[-1:]])
    else:
        speed = np.zeros(len(positions))
    sigma = speed_smoothing / dt
    if sigma > 0 and len(speed) > 1:
        speed = gaussian_filter1d(speed, sigma, mode="nearest")
    return TakeSignals(np.ascontiguousarray(local.reshape(len(local), -1)), speed, dt)


def search_factor(frame_time: float, search_rate: float) -> int:
    """Frames of the take averaged into one frame of the search: the nearest whole number to
    rate ÷ search rate, at least 1."""
    return max(1, int(round(1.0 / (frame_time * search_rate))))


def reduce_rate(values: np.ndarray, factor: int) -> np.ndarray:
    """The mean of every ``factor`` consecutive frames (the last block may be shorter):
    frame i of the result covers frames i·factor … (i + 1)·factor − 1."""
    values = np.asarray(values, dtype=np.float64)
    if factor == 1:
        return np.ascontiguousarray(values)
    starts = np.arange(0, len(values), factor)
    counts = np.minimum(factor, len(values) - starts).reshape((-1,) + (1,) * (values.ndim - 1))
    return np.ascontiguousarray(np.add.reduceat(values, starts, axis=0) / counts)
