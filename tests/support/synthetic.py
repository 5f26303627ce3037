"""A small synthetic group of recordings (a hip and an arm): the engine's, edits' and CLI's tests use it."""

from __future__ import annotations

import numpy as np

from mocap_studio.core.angles import wrap
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton

SKELETON = Skeleton(
    (
        Joint("Hips", -1, (0, 0, 0), ("Dx", "Dy", "Dz", "Rz", "Ry", "Rx")),
        Joint("Arm", 0, (10, 0, 0), ("Rz", "Ry", "Rx"), end_sites=((5, 0, 0),)),
    )
)


def synthetic_group(k=6, seed=0, flip=()):
    """K recordings of one motion with time warps; recordings in ``flip`` take a 180° branch."""
    rng = np.random.default_rng(seed)
    recordings = []
    for i in range(k):
        n = int(rng.integers(80, 100))
        u = np.linspace(0, 1, n) ** rng.uniform(0.9, 1.1)
        motion = np.zeros((n, 9))
        motion[:, 1] = 90
        motion[:, 3] = wrap(150 + 80 * np.sin(np.pi * u))  # Hips yaw crossing ±180
        motion[:, 4] = 20 * np.sin(2 * np.pi * u)
        motion[:, 6] = 60 * np.sin(np.pi * u) + rng.normal(0, 0.5, n)  # Arm.Rz
        motion[:, 7] = 30 * np.cos(np.pi * u) + rng.normal(0, 0.5, n)
        motion[:, 8] = 10 * u
        if i in flip:
            segment = slice(n // 3, 2 * n // 3)
            motion[segment, 6] = wrap(motion[segment, 6] + 180)
        recordings.append(Recording(SKELETON, 0.01, motion, warnings=[]))
    return recordings
