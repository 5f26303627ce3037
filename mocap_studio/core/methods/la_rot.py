"""LA-rot: the local-level model of docs/method.md §4 fitted to each joint's sign-aligned quaternion
components, smoothed and renormalised (docs/method.md §12; ``core/la_rot.py``)."""

from __future__ import annotations

from ..la_rot import la_rot_average
from .base import AveragingMethod
from .la import average_channel
from .rotation import whole_body


def _average_body(poses, parameters):
    fit = la_rot_average(
        poses.quaternions,
        poses.translations,
        shared_variance=parameters.shared_variance,
        reference=parameters.reference,
    )
    return fit.quaternions, fit.translations, {"converged": bool(fit.converged.all())}


METHOD = AveragingMethod(
    "la-rot",
    "LA-rot (Kalman, rotations)",
    "LA-rot",
    "#E69F00",
    whole_body(_average_body, average_channel),  # orange
    natural_measure="plain",
    twin="la",
    rotation_space=True,
)
