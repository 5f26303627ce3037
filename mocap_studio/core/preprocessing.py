"""Preprocessing (docs/method.md §3): resample, correct, rescale — every stage kept, per channel and per group.

The same step time-normalises the recordings as rotations (docs/method.md §12: ``pose_inputs``), once, for
the rotation-space methods and the 3D measures of every template."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .angles import CORRECTION_TOLERANCE, RESCALING_TOLERANCE, correct, rescale
from .channels import select_channels
from .errors import GroupError
from .group_input import GroupInput
from .pose_inputs import PoseInputs, pose_inputs
from .recording import Recording
from .skeleton import Skeleton


def resample_indices(source_frames: int, target_frames: int) -> np.ndarray:
    """Nearest neighbour: source index round(i·(N−1)/(L−1)); no new values are introduced."""
    if target_frames == 1 or source_frames == 1:
        return np.zeros(target_frames, dtype=np.int64)
    i = np.arange(target_frames)
    # np.rint rounds half to even, as R's round() (the paper's) and Python's round() do
    return np.rint(i * (source_frames - 1) / (target_frames - 1)).astype(np.int64)


def resample_motion(motion: np.ndarray, target_frames: int) -> np.ndarray:
    return np.asarray(motion)[resample_indices(len(motion), target_frames)]


@dataclass(frozen=True)
class ChannelStages:
    """One channel of K recordings on the common L-frame axis, at each preprocessing stage."""

    raw: np.ndarray  # (K, L) resampled file values, wrapped as recorded
    corrected: np.ndarray  # (K, L) after Alg. 2
    rescaled: np.ndarray  # (K, L) after Alg. 3: the input of LA and NA


def preprocess_channel(
    raw: np.ndarray,
    correction_tolerance: float = CORRECTION_TOLERANCE,
    rescaling_tolerance: float = RESCALING_TOLERANCE,
    reference: int = 0,
) -> ChannelStages:
    raw = np.asarray(raw, dtype=np.float64)
    corrected = correct(raw, correction_tolerance)
    rescaled = rescale(corrected, reference, rescaling_tolerance)
    return ChannelStages(raw=raw, corrected=corrected, rescaled=rescaled)


@dataclass(frozen=True)
class PreparedGroup:
    """A group ready to average (step 1 of the engine): on the common L-frame axis, every chosen
    channel through Alg. 2 and 3. The averaging methods read it; nothing here is mutated."""

    input: GroupInput
    frames: int  # L, the longest recording's frame count
    channels: list[str]  # the rotation channels of the chosen set, in skeleton order
    sources: list[Recording]  # each recording resampled to L frames (raw values)
    stack: np.ndarray  # (K, L, every channel of the file) the sources' motion
    stages: dict[str, ChannelStages]  # channel -> its stages
    poses: PoseInputs | None  # the recordings as joint rotations on the same L frames (slerp) and as
    # recorded; None when only paper methods' templates are asked for (``with_poses``)

    @property
    def skeleton(self) -> Skeleton:
        return self.input.recordings[0].skeleton


def preprocess_group(group_input: GroupInput, parameters, with_poses: bool = True) -> PreparedGroup:
    """Check the input, resample every recording to the longest one's length (docs/method.md §3) and
    correct and rescale each channel of the chosen set; GroupError for what cannot be averaged.
    ``with_poses``: the recordings as rotations too (the rotation-space methods and the 3D
    measures read them; LA and NA alone do not)."""
    group_input.check_averageable()
    recordings = group_input.recordings
    if not 0 <= parameters.reference < len(recordings):
        raise GroupError(
            f"reference recording {parameters.reference + 1} is not among the {len(recordings)}", group_input.path
        )
    skeleton = recordings[0].skeleton
    try:
        channels = select_channels(skeleton, parameters.channel_set)
    except ValueError as exc:
        raise GroupError(str(exc), group_input.path) from None
    frames = max(r.frames for r in recordings)
    sources = [r.with_motion(resample_motion(r.motion, frames)) for r in recordings]
    stack = np.stack([s.motion for s in sources])
    stages = {
        c: preprocess_channel(
            stack[:, :, skeleton.channel_index(c)].copy(),
            parameters.correction_tolerance,
            parameters.rescaling_tolerance,
            parameters.reference,
        )
        for c in channels
    }
    poses = pose_inputs(recordings, frames, parameters.reference) if with_poses else None
    return PreparedGroup(group_input, frames, channels, sources, stack, stages, poses)
