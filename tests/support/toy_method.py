"""A toy averaging method, and the template of a new one: the per-frame median of each channel.

In the product a method is one module of ``core/methods`` defining its ``METHOD`` like this one,
plus one line in the list of ``core/methods/__init__.py``; a test registers it instead
(the ``toy_method`` fixture of ``tests/conftest.py``), and every layer shows it from there.
"""

from __future__ import annotations

import numpy as np

from mocap_studio.core.methods import AveragingMethod, per_channel


def median_channel(rescaled, _parameters):
    return np.median(rescaled, axis=0), None


MEDIAN = AveragingMethod(
    "median", "Median (per frame)", "Median", "#009E73", per_channel(median_channel), natural_measure="plain"
)
