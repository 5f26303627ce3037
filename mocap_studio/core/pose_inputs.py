"""A group's recordings as joint rotations and poses: what LA-rot, NA-rot and the 3D measures read.

Built once per group by the preprocessing step (docs/method.md §12, §13) and shared by both
rotation-space methods and by every 3D measure of every template, so the slerp time
normalisation and the pose positions are the same for all of them:

- ``quaternions`` (K, L, J, 4): each recording's joint rotations time-normalised to the group's
  L frames by slerp, ``translations`` (K, L, P) its translation channels linearly
  (``la_rot.la_rot_inputs``): the inputs of LA-rot and NA-rot and of the plain measures;
- ``own_quaternions``: each recording at its own length, as recorded (the aligned measures align
  the template with the recording itself, not with a resampled copy);
- ``parents``, ``offsets``: the reference recording's skeleton, with which every pose is placed
  (``pose_positions``: root at the origin and translation channels ignored on every joint, so a
  walk is measured as a pose, not as a path, on the suit's skeleton and on Bandai Namco's, whose
  ``Hips`` below the root carries the translation);
- ``joints``: every joint's rotation order and, for one that is not a full Tait–Bryan triple,
  why it cannot be averaged as a rotation (``rotations.rotation_joints``).

Positions are computed when asked for (forward kinematics of the quaternions is cheap; keeping
them would nearly double a group's memory, which the review workspace keeps per group).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .la_rot import la_rot_inputs
from .pose_positions import root_relative_positions, skeleton_arrays
from .recording import Recording
from .rotations import JointRotation, joint_quaternions, rotation_joints

__all__ = ["PoseInputs", "pose_inputs"]


@dataclass(frozen=True)
class PoseInputs:
    quaternions: np.ndarray  # (K, L, J, 4) slerp time-normalised joint rotations
    translations: np.ndarray  # (K, L, P) translation channels, linearly time-normalised (P may be 0)
    own_quaternions: tuple[np.ndarray, ...]  # K × (N_k, J, 4), each recording as recorded
    parents: np.ndarray  # (J,) of the reference recording
    offsets: np.ndarray  # (J, 3) of the reference recording
    joints: tuple[JointRotation, ...]
    reference: int  # the recording whose offsets place every pose

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def per_channel_joints(self) -> list[JointRotation]:
        """Joints with rotation channels that are not a full Tait–Bryan triple: the rotation-space
        methods average them per channel, as the paper does."""
        return [j for j in self.joints if j.columns and not j.tait_bryan]

    def positions(self, quaternions) -> np.ndarray:
        """Root-relative joint positions (..., J, 3) of joint rotations (..., J, 4), docs/method.md §13."""
        return root_relative_positions(quaternions, self.parents, self.offsets)

    def resampled_positions(self) -> np.ndarray:
        return self.positions(self.quaternions)

    def own_positions(self) -> list[np.ndarray]:
        return [self.positions(q) for q in self.own_quaternions]


def pose_inputs(recordings: Sequence[Recording], frames: int, reference: int = 0) -> PoseInputs:
    """The recordings of one skeleton (checked by the caller) as rotations on L = ``frames``."""
    recordings = list(recordings)
    quaternions, translations = la_rot_inputs(recordings, frames)
    parents, offsets = skeleton_arrays(recordings[reference].skeleton)
    return PoseInputs(
        quaternions=quaternions,
        translations=translations,
        own_quaternions=tuple(joint_quaternions(r.skeleton, r.motion) for r in recordings),
        parents=parents,
        offsets=offsets,
        joints=tuple(rotation_joints(recordings[0].skeleton)),
        reference=int(reference),
    )
