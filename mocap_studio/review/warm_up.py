"""Get the averaging engine ready before the first group is averaged.

The numba kernels (``kernels/``) compile the first time they run after an install (about 20 s on
two cores) and are loaded from their cache afterwards. Averaging a tiny made-up group through the
same engine the window uses runs every kernel the default averaging, its metrics, flagging and
LCAC need, so that cost is paid while the welcome pane shows, not at the first real group (and
in the built application, whose caches ship with it, it is only the loading).
"""

from __future__ import annotations

import time

import numpy as np

from ..core.bvh import parse_bvh
from ..core.edits import LcacEdit
from ..core.engine import average_group
from ..core.parameters import AveragingParameters
from ..core.recording import Recording

TINY_HIERARCHY = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
"""
FRAMES = 40


def tiny_group(count: int = 3) -> list[Recording]:
    """``count`` short repetitions of a two-joint movement, slightly time-shifted."""
    still = parse_bvh(
        TINY_HIERARCHY + "MOTION\nFrames: 1\nFrame Time: 0.01\n" + " ".join(["0"] * 9) + "\n", source="warm-up"
    )
    skeleton = still.skeleton
    t = np.linspace(0.0, 1.0, FRAMES)
    recordings = []
    for k in range(count):
        motion = np.zeros((FRAMES, skeleton.channel_count))
        phase = 2 * np.pi * (t + 0.03 * k)
        motion[:, 1] = 90.0
        motion[:, 3:] = 30.0 * np.sin(phase)[:, None] * np.arange(1, skeleton.channel_count - 2)[None, :]
        recordings.append(still.with_motion(motion))
    return recordings


def warm_up_engine() -> float:
    """Average the tiny group with LA and NA, with LCAC on one channel; the seconds it took."""
    started = time.perf_counter()
    result = average_group(tiny_group(), AveragingParameters(), group_path="warm-up")
    LcacEdit.on(result, result.channels[-1]).apply(result)
    return time.perf_counter() - started
