"""NA: the paper's nonlinear averaging, DTW barycenter averaging of each channel (docs/method.md §5)."""

from __future__ import annotations

from ...kernels.parallel import core_count
from ..dtw_memory import dba_lanes_bytes, require_dtw_memory
from ..na import na_average
from .base import AveragingMethod, per_channel


def average_channel(rescaled, parameters):
    # na_average names the options as the DBA kernels do (max_iter, tol, window)
    result = na_average(
        rescaled, max_iter=parameters.dba_iterations, tol=parameters.dba_tolerance, window=parameters.dtw_window
    )
    return result.average, None


_plan_channels = per_channel(average_channel)


def _plan(prepared, parameters):
    """One task per channel, once the DTW of a channel is known to fit in memory (its tasks run
    on every core at once, each with its own matrices)."""
    series, frames = len(prepared.input.recordings), prepared.frames
    require_dtw_memory(
        "NA",
        dba_lanes_bytes(frames, frames, series),
        parameters.dtw_memory_budget,
        frames=f"{series} recordings of {frames} frames",
        at_once=min(core_count(), len(prepared.channels)),
        group=prepared.input.path,
    )
    return _plan_channels(prepared, parameters)


METHOD = AveragingMethod(
    "na",
    "NA (DBA)",
    "NA",
    "#56B4E9",
    _plan,  # Okabe–Ito sky blue: NA cool, and it reads on the 3D floor
    natural_measure="aligned",
    twin="na-rot",
    paper=True,
)
