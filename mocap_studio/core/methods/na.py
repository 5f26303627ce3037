"""NA: the paper's nonlinear averaging, DTW barycenter averaging of each channel (SPEC §5)."""

from __future__ import annotations

from ..na import na_average
from .base import AveragingMethod, per_channel, register


def _average_channel(rescaled, parameters):
    # na_average names the options as the DBA kernels do (max_iter, tol, window)
    result = na_average(
        rescaled, max_iter=parameters.dba_iterations, tol=parameters.dba_tolerance, window=parameters.dtw_window
    )
    return result.average, None


register(AveragingMethod("na", "NA (DBA)", per_channel(_average_channel)))
