"""Get the averaging engine ready before the first group is averaged.

The numba kernels (``kernels/``) compile the first time they run after an install (a minute or
more on two cores) and are loaded from their cache afterwards. Averaging a tiny made-up group
through the same engine the window uses runs every kernel the default averaging, its metrics,
flagging and LCAC need. ``.ci/install`` does it once (``mocap-studio --prepare-engine``), so the
first real group averages as fast as any later one; otherwise the window does it at start, while
the welcome pane shows each step and the time left (in the built application, whose caches ship
with it, it is only the loading). It goes one method at a time, so its progress is real.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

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


@dataclass(frozen=True)
class WarmUpStep:
    label: str
    parameters: AveragingParameters
    share: float  # of a cold warm-up's time, as measured (COLD_SECONDS_IDLE)


# One method at a time, so that the progress is real: each step compiles what its method needs
# (the first also the metrics, the last the 3D measures, the flags and LCAC).
STEPS = (
    WarmUpStep("LA (Kalman filter)", AveragingParameters(methods=("la",), geodesic_threshold=None), 0.31),
    WarmUpStep("NA (DTW barycenter averaging)", AveragingParameters(methods=("na",), geodesic_threshold=None), 0.54),
    WarmUpStep(
        "LA-rot and NA-rot",
        AveragingParameters(methods=("la-rot", "na-rot"), geodesic_threshold=None),
        0.11,
    ),
    WarmUpStep("3D measures, flags and LCAC", AveragingParameters(), 0.04),
)

# The whole of a cold warm-up on two idle cores, what the first estimate says before a step has
# finished: measured 382 s under a load of 16-18 on two cores (118 s LA, 208 s NA, 42 s LA-rot
# and NA-rot, 13 s the rest: the shares above) and 189 s under 8-11, about 45 s of two cores'
# whole time (docs/development.md, "numba caches").
COLD_SECONDS_IDLE = 50.0

WarmUpProgress = Callable[[float, str], None]  # (share done 0..1, the step now running)


def warm_up_engine(progress: WarmUpProgress | None = None) -> float:
    """Average the tiny group with every step's methods, then with the defaults and LCAC on one
    channel; the seconds it took. ``progress`` hears the share done before each step and 1.0 at
    the end."""
    started = time.perf_counter()
    recordings = tiny_group()
    done = 0.0
    for step in STEPS:
        if progress is not None:
            progress(done, step.label)
        result = average_group(recordings, step.parameters, group_path="warm-up")
        if step is STEPS[-1]:
            LcacEdit.on(result, result.channels[-1]).apply(result)
        done += step.share
    if progress is not None:
        progress(1.0, "ready")
    return time.perf_counter() - started


def seconds_left(share_done: float, elapsed: float) -> float | None:
    """What the rest should take at the pace so far; None before a step has finished (then only
    the measured figure, ``COLD_SECONDS_IDLE``, can be said)."""
    if share_done <= 0.0:
        return None
    return max(0.0, elapsed * (1.0 - share_done) / share_done)


def describe_progress(share_done: float, step: str, elapsed: float) -> str:
    """One line for the welcome pane: what compiles now and how long the rest should take."""
    left = seconds_left(share_done, elapsed)
    if left is None:
        estimate = f"about {COLD_SECONDS_IDLE:.0f} s on two idle cores, longer on a busy machine"
    elif left < 90:
        estimate = f"about {max(5, round(left / 5) * 5):.0f} s left"
    else:
        estimate = f"about {left / 60:.0f} min left"
    number = next((k for k, s in enumerate(STEPS, 1) if s.label == step), len(STEPS))
    return f"step {number} of {len(STEPS)}, compiling {step}; {estimate}"
