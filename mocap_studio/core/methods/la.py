"""LA: the paper's linear averaging, a Kalman local-level fit of each channel (docs/method.md §4)."""

from __future__ import annotations

from ..la import fit_local_level
from .base import AveragingMethod, per_channel


def average_channel(rescaled, parameters):
    fit = fit_local_level(rescaled.T, shared_variance=parameters.shared_variance)
    return fit.mean, fit.var


METHOD = AveragingMethod(
    "la",
    "LA (Kalman)",
    "LA",
    "#D55E00",
    per_channel(average_channel),  # Okabe–Ito vermillion: LA warm
    natural_measure="plain",
    twin="la-rot",
    paper=True,
)
