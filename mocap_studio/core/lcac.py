"""LCAC — last-chance angle correction (docs/method.md §6, Alg. 4).

Works in sin/cos space, where a wrong period cannot exist: align every recording to the
reference on (sin c, sin c2), warp sin c and cos c onto the reference's time axis, average both
with LA, median-filter, and come back with atan2.
"""

from __future__ import annotations

import numpy as np

from ..kernels.dtw import dtw_path
from .angles import wrap
from .la import fit_local_level


def warp_onto_reference(path: np.ndarray, query: np.ndarray, reference_length: int) -> np.ndarray:
    """Each reference index takes the mean of the query samples aligned to it."""
    sums = np.bincount(path[:, 0], weights=query[path[:, 1]], minlength=reference_length)
    counts = np.bincount(path[:, 0], minlength=reference_length)
    return sums / counts


def companion_by_sine_variance(candidates: dict[str, np.ndarray]) -> str:
    """docs/method.md §6 default: of the joint's other rotation channels, the one whose sine varies most."""
    return max(candidates, key=lambda name: float(np.var(np.sin(np.radians(candidates[name])))))


def last_chance_correction(
    channel: np.ndarray,
    companion: np.ndarray,
    *,
    reference: int = 0,
    median_window: int = 5,
    shared_variance: bool = True,
) -> np.ndarray:
    """channel, companion: (K, L) resampled raw angles in degrees. Returns (L,) in [−180, 180)."""
    c = np.radians(np.asarray(channel, dtype=np.float64))
    c2 = np.radians(np.asarray(companion, dtype=np.float64))
    if c.shape != c2.shape or c.ndim != 2:
        raise ValueError(f"channel and companion must both be (K, L); got {c.shape} and {c2.shape}")
    k_count, length = c.shape
    sines, cosines, sines2 = np.sin(c), np.cos(c), np.sin(c2)
    reference_signal = np.column_stack([sines[reference], sines2[reference]])
    warped_sin = sines.copy()
    warped_cos = cosines.copy()
    for k in range(k_count):
        if k == reference:
            continue
        _, path = dtw_path(reference_signal, np.column_stack([sines[k], sines2[k]]))
        warped_sin[k] = warp_onto_reference(path, sines[k], length)
        warped_cos[k] = warp_onto_reference(path, cosines[k], length)
    mean_sin = fit_local_level(warped_sin.T, shared_variance=shared_variance).mean
    mean_cos = fit_local_level(warped_cos.T, shared_variance=shared_variance).mean
    from scipy.ndimage import median_filter  # here, not at import: scipy.ndimage costs every run ~0.15 s

    mean_sin = median_filter(mean_sin, size=median_window, mode="nearest")
    mean_cos = median_filter(mean_cos, size=median_window, mode="nearest")
    return wrap(np.degrees(np.arctan2(mean_sin, mean_cos)))
