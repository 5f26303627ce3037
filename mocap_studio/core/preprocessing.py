"""Preprocessing of a group channel (SPEC §3): resample, correct, rescale — every stage kept."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .angles import CORRECTION_TOLERANCE, RESCALING_TOLERANCE, correct, rescale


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
