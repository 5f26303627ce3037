"""LA-rot: the paper's local-level average applied to joint rotations (docs/method.md §12).

Per joint, the K recordings' unit quaternions on a common L-frame axis are four ordinary
signals — once every sample has been given the sign of one hemisphere, since q and −q are the
same rotation and their components are not. Each component is fitted with §4's model
(:func:`mocap_studio.core.la.fit_local_level`: same model, same shared / per-recording
observation-variance option, same statsmodels oracle) and the smoothed state, renormalised to unit
length, is the template's rotation. Root translation (and every other translation channel) is the
per-frame mean of the time-normalised values (§2).

Choices where §12 leaves room:
- time normalisation is slerp of each joint's track to L = the longest recording's frame count
  (source index i·(N−1)/(L−1)), translations linearly (``rotations.slerp_resample``);
- the hemisphere of frame t is the reference recording's rotation at t (``reference``, the
  group's first by default, as for Alg. 3): the template is not known before the fit, and the
  reference is a real rotation at the same time. The reference's own track is made continuous
  first (and given w ≥ 0 at frame 0), so the component signals do not jump where the reference's
  stored sign would; every other recording is then aligned frame by frame, which makes the
  result independent of the sign of any stored quaternion and of the Euler branch it came from;
- a joint is averaged whether or not it has a Tait–Bryan triple (its rotation is still one
  rotation); writing it back as Euler channels needs one (``rotations.template_motion``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..kernels.parallel import parallel_map
from .la import fit_local_level
from .quaternions import align_to_hemisphere, make_continuous, normalise
from .recording import Recording
from .rotations import recording_tracks

__all__ = ["LaRotResult", "hemisphere_aligned", "la_rot_average", "la_rot_inputs", "la_rot_recordings"]


@dataclass(frozen=True)
class LaRotResult:
    quaternions: np.ndarray  # (L, J, 4) unit template rotations, scalar first
    translations: np.ndarray | None  # (L, P) per-frame mean of the translation channels
    variance: np.ndarray  # (L, J, 4) smoothed variance of each quaternion component (before renormalising)
    state_variance: np.ndarray  # (J, 4) fitted q of each component's model
    observation_variance: np.ndarray  # (J, 4, K) fitted h (all equal per component when shared)
    converged: np.ndarray  # (J, 4) bool, the ML fit of each component
    reference: int
    shared_variance: bool


def hemisphere_aligned(quaternions, reference: int = 0) -> np.ndarray:
    """(K, L, J, 4) → the same rotations with every sample in the hemisphere of the reference
    recording's quaternion at that frame and joint; the reference's track made continuous, with
    w ≥ 0 at its first frame."""
    q = np.asarray(quaternions, dtype=np.float64)
    if q.ndim != 4 or q.shape[-1] != 4:
        raise ValueError(f"quaternions must be (K, L, J, 4); got {q.shape}")
    if not 0 <= reference < q.shape[0]:
        raise ValueError(f"reference recording {reference + 1} is not among the {q.shape[0]}")
    track = make_continuous(q[reference], axis=0)  # (L, J, 4)
    track = track * np.where(track[0, :, 0] < 0.0, -1.0, 1.0)[None, :, None]
    return align_to_hemisphere(q, track[None])


def _fit_components(aligned: np.ndarray, shared_variance: bool, n_jobs):
    """One local-level fit per (joint, component) on the shared pool."""
    joints = aligned.shape[2]
    items = [(j, c) for j in range(joints) for c in range(4)]

    def run(item):
        j, c = item
        return fit_local_level(aligned[:, :, j, c].T, shared_variance=shared_variance)

    return items, parallel_map(run, items, n_jobs)


def la_rot_average(
    quaternions,
    translations=None,
    *,
    shared_variance: bool = True,
    reference: int = 0,
    n_jobs: int | None = None,
) -> LaRotResult:
    """LA-rot template of K time-normalised recordings.

    quaternions: (K, L, J, 4) unit quaternions (any signs); translations: (K, L, P) or None.
    ``shared_variance`` as in §4; ``reference``: the recording whose hemisphere every frame is
    averaged in; ``n_jobs``: threads of the shared pool (1: serial).
    """
    aligned = hemisphere_aligned(quaternions, reference)
    k, length, joints, _ = aligned.shape
    items, fits = _fit_components(np.ascontiguousarray(aligned), shared_variance, n_jobs)
    mean = np.empty((length, joints, 4))
    variance = np.empty((length, joints, 4))
    state_variance = np.empty((joints, 4))
    observation_variance = np.empty((joints, 4, k))
    converged = np.empty((joints, 4), dtype=bool)
    for (j, c), fit in zip(items, fits):
        mean[:, j, c], variance[:, j, c] = fit.mean, fit.var
        state_variance[j, c], observation_variance[j, c] = fit.q, fit.h
        converged[j, c] = fit.converged
    mean_translation = None
    if translations is not None:
        t = np.asarray(translations, dtype=np.float64)
        if t.ndim != 3 or t.shape[:2] != (k, length):
            raise ValueError(f"translations must be ({k}, {length}, P); got {t.shape}")
        mean_translation = t.mean(axis=0)
    return LaRotResult(
        quaternions=normalise(mean),
        translations=mean_translation,
        variance=variance,
        state_variance=state_variance,
        observation_variance=observation_variance,
        converged=converged,
        reference=int(reference),
        shared_variance=bool(shared_variance),
    )


def la_rot_inputs(recordings: Sequence[Recording], frames: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Recordings of one skeleton → (quaternions (K, L, J, 4), translations (K, L, P)), every
    recording time-normalised to L = ``frames`` (default: the longest recording's count)."""
    recordings = list(recordings)
    if not recordings:
        raise ValueError("no recordings")
    first = recordings[0]
    for recording in recordings[1:]:
        difference = first.skeleton.first_difference(recording.skeleton)
        if difference is not None:
            raise ValueError(f"{recording.name} does not match {first.name}: {difference}")
    length = max(r.frames for r in recordings) if frames is None else int(frames)
    tracks = [recording_tracks(r, length) for r in recordings]
    return np.stack([q for q, _ in tracks]), np.stack([t for _, t in tracks])


def la_rot_recordings(
    recordings: Sequence[Recording], *, shared_variance: bool = True, reference: int = 0, n_jobs: int | None = None
) -> LaRotResult:
    """:func:`la_rot_inputs` then :func:`la_rot_average`; translations are None when the skeleton
    has no translation channel."""
    quaternions, translations = la_rot_inputs(recordings)
    return la_rot_average(
        quaternions,
        translations if translations.shape[-1] else None,
        shared_variance=shared_variance,
        reference=reference,
        n_jobs=n_jobs,
    )
