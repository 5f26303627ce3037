"""Angle arithmetic of the paper (Alg. 1–3, eq. 6), vectorised over recordings."""

from __future__ import annotations

import numpy as np

CORRECTION_TOLERANCE = 120.0  # τc, Alg. 2
RESCALING_TOLERANCE = 300.0  # τr, Alg. 3


def wrap(angle):
    """Alg. 1: into [−180, 180)."""
    return np.mod(np.asarray(angle, dtype=np.float64) + 180.0, 360.0) - 180.0


def correct(signal: np.ndarray, tolerance: float = CORRECTION_TOLERANCE) -> np.ndarray:
    """Alg. 2 along the last axis: add ±360 after every wrap-around jump; output lives in ℝ.

    The paper compares wrap(out[t−1]) with wrap(out[t]) while out[t] is still x[t]; since wrap
    ignores whole turns both are functions of x alone, so the running correction is a cumsum.
    """
    x = np.asarray(signal, dtype=np.float64)
    w = wrap(x)
    p, a = w[..., :-1], w[..., 1:]
    step = np.where((p > tolerance) & (a < -tolerance), 360.0, 0.0)
    step -= np.where((p < -tolerance) & (a > tolerance), 360.0, 0.0)
    out = x.copy()
    out[..., 1:] += np.cumsum(step, axis=-1)
    return out


def rescale(signals: np.ndarray, reference: int = 0, tolerance: float = RESCALING_TOLERANCE) -> np.ndarray:
    """Alg. 3 on (K, L): one pass per sample, moving every other recording toward the reference's period."""
    s = np.array(signals, dtype=np.float64, copy=True)
    ref = s[reference]
    d = ref[None, :] - s
    shift = np.where(d > tolerance, 360.0, 0.0) - np.where(d < -tolerance, 360.0, 0.0)
    shift[reference] = 0.0
    return s + shift


def angular_difference(x, y) -> np.ndarray:
    """Eq. 6: |x − y| folded into [0, 180]."""
    d = np.mod(np.abs(np.asarray(x, dtype=np.float64) - np.asarray(y, dtype=np.float64)), 360.0)
    return np.where(d > 180.0, 360.0 - d, d)


def circular_mean(angles: np.ndarray, axis: int = 0) -> np.ndarray:
    """Mean direction in degrees, wrapped into [−180, 180)."""
    a = np.radians(np.asarray(angles, dtype=np.float64))
    return wrap(np.degrees(np.arctan2(np.sin(a).mean(axis=axis), np.cos(a).mean(axis=axis))))
