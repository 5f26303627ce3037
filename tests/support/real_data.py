"""Channels of the real recordings in ``../shared/data``, resampled by docs/method.md §3's rule.

A test that asks for a group that is not there is skipped, saying where the data was looked for.
Small, hard cases are chosen on purpose: every recording of ``shorin_ryu/session1/gedan_barai_left``
(30–51 frames) crosses ±180° in ``LeftArm.Rz``; ``bandai_namco_1/run`` (15 styles, 69–111 frames,
30 fps, another skeleton) crosses it in ``UpperLeg_R.Rz``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from . import naive

SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"

SHORIN_CROSSING = ("shorin_ryu/session1/gedan_barai_left", "LeftArm.Rz", "LeftArm.Rx")
BANDAI_CROSSING = ("bandai_namco_1/run", "UpperLeg_R.Rz", "UpperLeg_R.Rx")


def group_recordings(group: str, count: int | None = None):
    from mocap_studio.core.bvh import read_bvh

    folder = SHARED_DATA / group
    if not folder.is_dir():
        pytest.skip(f"real recordings not found at {folder} (the shared/ folder beside the repo)")
    files = sorted(folder.glob("*.bvh"))[:count]
    return [read_bvh(f) for f in files]


def group_channels(group: str, channels, count: int | None = None, frames: int | None = None) -> list[np.ndarray]:
    """(K, L) raw values of each channel, every recording resampled to ``frames`` (default: the
    longest recording's count) with docs/method.md §3's nearest-neighbour rule."""
    recordings = group_recordings(group, count)
    length = frames or max(r.frames for r in recordings)
    out = []
    for channel in channels:
        rows = [naive.resample(list(r.channel(channel)), length) for r in recordings]
        out.append(np.array(rows, dtype=np.float64))
    return out
