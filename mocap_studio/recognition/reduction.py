"""What the averaging of a classifier's template needs: only the joints the features are built from.

Averaging the reduced recordings gives the same features as averaging the full ones (every
channel is averaged on its own) at a fraction of the cost.
"""

from __future__ import annotations

from ..core.recording import Recording
from ..core.skeleton import Joint, Skeleton
from .features import driving_channels


def feature_skeleton(skeleton: Skeleton, joints, *, rigid_invariant: bool) -> tuple[Skeleton, list[int]]:
    """The joints on the way from the root to ``joints``, keeping only the rotation channels that
    move them (:func:`.features.driving_channels`) and every translation channel.

    Returns the reduced skeleton and, for each of its channels, the column in the full motion.
    """
    needed_channels = set(driving_channels(skeleton, joints, rigid_invariant=rigid_invariant))
    keep = set()
    for name in joints:
        i = skeleton.joint_index(name)
        while i >= 0:
            keep.add(i)
            i = skeleton.joints[i].parent
    kept = sorted(keep)
    new_index = {old: new for new, old in enumerate(kept)}
    reduced, columns = [], []
    slices = skeleton.joint_channel_slices()
    for old in kept:
        joint = skeleton.joints[old]
        channels = []
        for k, channel in enumerate(joint.channels):
            if channel.startswith("D") or f"{joint.name}.{channel}" in needed_channels:
                channels.append(channel)
                columns.append(slices[old].start + k)
        reduced.append(
            Joint(
                name=joint.name,
                parent=-1 if joint.parent < 0 else new_index[joint.parent],
                offset=joint.offset,
                channels=tuple(channels),
                end_sites=(),
            )
        )
    return Skeleton(tuple(reduced)), columns


def reduce_recording(recording: Recording, joints, *, rigid_invariant: bool) -> Recording:
    skeleton, columns = feature_skeleton(recording.skeleton, joints, rigid_invariant=rigid_invariant)
    return Recording(
        skeleton=skeleton,
        frame_time=recording.frame_time,
        motion=recording.motion[:, columns],
        source=recording.source,
        warnings=list(recording.warnings),
    )
