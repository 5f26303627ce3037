"""NA-rot: DTW barycenter averaging of whole poses, one time warp for every joint, chordal mean
of the aligned rotations (docs/method.md §12; ``core/na_rot.py``)."""

from __future__ import annotations

from ..na_rot import na_rot_average
from .base import AveragingMethod
from .na import average_channel
from .rotation import whole_body


def _average_body(poses, parameters):
    result = na_rot_average(
        poses.quaternions,
        poses.translations,
        poses.parents,
        poses.offsets,
        max_iter=parameters.dba_iterations,
        tol=parameters.dba_tolerance,
        window=parameters.dtw_window,
    )
    details = {
        "medoid": result.medoid,
        "medoid_sampled": result.medoid_sampled,
        "iterations": result.iterations,
        "cost": result.cost,
    }
    return result.quaternions, result.translations, details


METHOD = AveragingMethod(
    "na-rot",
    "NA-rot (DBA, whole poses)",
    "NA-rot",
    "#0072B2",
    whole_body(_average_body, average_channel),  # blue
    natural_measure="aligned",
    twin="na",
    rotation_space=True,
)
