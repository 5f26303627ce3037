"""Local costs of DTW (docs/method.md §5 and §8): what one cell (i, j) of the cost matrix adds.

``"abs"`` = |x_i - y_j| (the Euclidean norm for vector samples), ``"angle"`` = the circular
difference of eq. 6 (d = |x - y| mod 360; if d > 180 then 360 - d), 1-D only.

Kernels take the cost as a function argument of an inline helper, chosen once per call by
``with_scalar_cost``: numba then compiles one specialised loop per cost. (A cost chosen per
cell, by a branch on the metric code, made the one-pair sweep 25x slower, measured.) Eq. 6
needs a libm ``fmod``, which also keeps a loop from vectorising; where every |x_i - y_j| < 720
(always, for preprocessed angles) the kernels use an exact form without it
(``faster_metric``), so a caller never has to choose.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["METRIC_ABS", "METRIC_ANGLE", "METRIC_ANGLE_BELOW_720", "metric_code"]

METRIC_ABS = 0  # |x - y| (for vector samples the Euclidean norm, in the nd kernels)
METRIC_ANGLE = 1  # eq. 6, scalar samples only
METRIC_ANGLE_BELOW_720 = 2  # eq. 6 where every |x - y| < 720, without fmod


@njit(inline="always")
def abs_difference(a, b):
    return abs(a - b)


@njit(inline="always")
def angle_difference(a, b):
    d = abs(a - b) % 360.0
    if d > 180.0:
        d = 360.0 - d
    return d


@njit(inline="always")
def angle_difference_below_720(a, b):
    """eq. 6 for |a - b| < 720 without the libm call (so loops vectorise): there
    |a - b| mod 360 is |a - b| or |a - b| - 360, both exact (Sterbenz), as fmod is."""
    d = abs(a - b)
    d = d - 360.0 if d >= 360.0 else d
    return 360.0 - d if d > 180.0 else d


@njit(nogil=True, cache=True)
def euclidean_distance(a, b):
    """||a - b|| of two vector samples (1-D arrays of equal length); a plain function, as
    every helper that takes arrays (see ``kernels``)."""
    s = 0.0
    for k in range(a.shape[0]):
        t = a[k] - b[k]
        s += t * t
    return math.sqrt(s)


@njit(inline="always")
def faster_metric(metric, x, y):
    """METRIC_ANGLE_BELOW_720 in place of METRIC_ANGLE when every |x_i - y_j| < 720 (the bound
    max(max x - min y, max y - min x) is exact: rounding is monotone)."""
    if metric == METRIC_ANGLE and max(x.max() - y.min(), y.max() - x.min()) < 720.0:
        return METRIC_ANGLE_BELOW_720
    return metric


@njit(inline="always")
def with_scalar_cost(metric, kernel, args):
    """kernel(cost, args) with the cost function of a scalar metric code."""
    if metric == METRIC_ABS:
        return kernel(abs_difference, args)
    if metric == METRIC_ANGLE_BELOW_720:
        return kernel(angle_difference_below_720, args)
    return kernel(angle_difference, args)


def metric_code(metric: str, ndim: int) -> int:
    """The kernels' code of a metric name for series of 1 or 2 dimensions."""
    if metric == "abs":
        return METRIC_ABS
    if metric == "angle":
        if ndim != 1:
            raise ValueError('metric="angle" is defined for 1-D series only')
        return METRIC_ANGLE
    raise ValueError(f'metric must be "abs" or "angle"; got {metric!r}')
