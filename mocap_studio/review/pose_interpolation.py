"""Poses between two frames, for slow motion that moves at every picture.

At 0.25× a 30 fps recording has 7.5 frames a second: drawn frame by frame it steps. Between
frames f and f + 1, at fraction t, each joint's local rotation is the slerp of its two rotations
(``core.rotations.slerp``, the shorter arc) and its translation the linear blend; forward
kinematics (docs/method.md §9) of that gives every joint and End Site. At whole frames this is exactly
``core.kinematics.forward_kinematics``; between them no bone changes length, as blending the
positions would make it. Several recordings of one skeleton are done in one vectorised pass, and
so are their whole takes (``poses``: a scene's forward kinematics at a tenth of the cost).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.kinematics import Pose
from ..core.quaternions import quaternion_to_matrix
from ..core.recording import Recording
from ..core.rotations import joint_quaternions, slerp

__all__ = ["PoseTracks", "split_position"]


def split_position(position: float, frames: int) -> tuple[int, int, float]:
    """(frame before, frame after, fraction) of a fractional frame ``position``: between the last
    frame and the first again (a loop) the last frame is held, nothing is blended across the seam."""
    frame = min(max(int(math.floor(position + 1e-9)), 0), frames - 1)
    fraction = min(max(position - frame, 0.0), 1.0)
    if frame >= frames - 1 or fraction < 1e-9:
        return frame, frame, 0.0
    return frame, frame + 1, fraction


def _local_translations(recording: Recording) -> np.ndarray:
    """(L, J, 3): a joint's translation channels where it has them, else its offset (docs/method.md §9:
    position channels replace the offset)."""
    skeleton, motion = recording.skeleton, np.asarray(recording.motion, dtype=np.float64)
    out = np.broadcast_to(skeleton.offsets, (motion.shape[0],) + skeleton.offsets.shape).copy()
    for j, (joint, columns) in enumerate(zip(skeleton.joints, skeleton.joint_channel_slices())):
        for k, channel in enumerate(joint.channels):
            if channel[0] == "D":
                out[:, j, "xyz".index(channel[1])] = motion[:, columns.start + k]
    return out


def _end_site_offsets(recording: Recording) -> np.ndarray:
    sites = [site for joint in recording.skeleton.joints for site in joint.end_sites]
    return np.array(sites, dtype=np.float64).reshape(-1, 3)


class PoseTracks:
    """The local rotations and translations of recordings of one skeleton, over one time axis."""

    def __init__(self, recordings: list[Recording]):
        if not recordings:
            raise ValueError("no recordings to interpolate")
        skeleton = recordings[0].skeleton
        self.frames = recordings[0].frames
        if any(r.frames != self.frames or r.skeleton.first_difference(skeleton) is not None for r in recordings):
            raise ValueError("the recordings must share one skeleton and one time axis")
        self.parents = [j.parent for j in skeleton.joints]
        self.rotations = np.stack([joint_quaternions(r.skeleton, r.motion) for r in recordings])  # (S, L, J, 4)
        self.translations = np.stack([_local_translations(r) for r in recordings])  # (S, L, J, 3)
        self.site_parents = [j for j, joint in enumerate(skeleton.joints) for _ in joint.end_sites]
        self.names = tuple(
            [j.name for j in skeleton.joints] + [f"{skeleton.joints[j].name}.End" for j in self.site_parents]
        )
        self.point_parents = np.array(self.parents + self.site_parents, dtype=np.int64)
        self.site_offsets = np.stack([_end_site_offsets(r) for r in recordings])  # (S, E, 3): each file's own

    def poses(self) -> list[Pose]:
        """Every recording's ``kinematics.Pose`` over the whole time axis: the same points as
        ``forward_kinematics`` (docs/method.md §9), for all recordings and frames in one vectorised pass."""
        count, frames, joints = self.rotations.shape[:3]
        local = quaternion_to_matrix(self.rotations).reshape(count * frames, joints, 3, 3)
        translations = self.translations.reshape(count * frames, joints, 3)
        sites = np.repeat(self.site_offsets, frames, axis=0)
        points = self._forward_kinematics(local, translations, sites).reshape(count, frames, -1, 3)
        return [Pose(self.names, self.point_parents, p, joints) for p in points]

    def positions(self, position: float) -> np.ndarray:
        """(S, P, 3): every joint, then every End Site (``kinematics.Pose`` order), at ``position``."""
        before, after, fraction = split_position(position, self.frames)
        rotations = self.rotations[:, before]
        translations = self.translations[:, before]
        if after != before:
            rotations = slerp(rotations, self.rotations[:, after], fraction)
            translations = (1.0 - fraction) * translations + fraction * self.translations[:, after]
        return self._forward_kinematics(quaternion_to_matrix(rotations), translations, self.site_offsets)

    def _forward_kinematics(self, local: np.ndarray, translations: np.ndarray, site_offsets: np.ndarray) -> np.ndarray:
        """(N, P, 3) points of N poses: local rotations (N, J, 3, 3), translations (N, J, 3), End
        Site offsets (N, E, 3)."""
        count, joints = local.shape[0], local.shape[1]
        points = np.empty((count, joints + len(self.site_parents), 3))
        world = np.empty_like(local)
        for j, parent in enumerate(self.parents):
            if parent < 0:
                points[:, j] = translations[:, j]
                world[:, j] = local[:, j]
            else:
                points[:, j] = points[:, parent] + np.einsum("sij,sj->si", world[:, parent], translations[:, j])
                world[:, j] = world[:, parent] @ local[:, j]
        if self.site_parents:
            parents = np.array(self.site_parents)
            points[:, joints:] = points[:, parents] + np.einsum("spij,spj->spi", world[:, parents], site_offsets)
        return points
