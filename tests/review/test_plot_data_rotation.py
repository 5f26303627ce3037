"""The channel plots draw the rotation-space templates' Euler channels too."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.angles import wrap
from mocap_studio.review.plot_data import channel_plot_data
from support.review_synthetic import synthetic_result


@pytest.fixture(scope="module")
def result():
    return synthetic_result(count=5, frames=30, seed=7)


def test_every_computed_rotation_template_has_its_curve_on_the_paper_templates_turn(result):
    if not getattr(result, "rotation_motion", None):
        pytest.skip("this result computed no rotation-space template")
    for channel in ("LeftForearm.Rz", "RightThigh.Rx", "Hips.Ry"):
        data = channel_plot_data(result, channel)
        assert list(data.templates) == ["la", "na", "la-rot", "na-rot"]
        column = result.skeleton_template.skeleton.channel_index(channel)
        for method, paper in (("la-rot", "la"), ("na-rot", "na")):
            curve = data.templates[method]
            # the template's own angle, as its file has it (wrapped), ...
            np.testing.assert_allclose(wrap(curve), wrap(result.template(method).motion[:, column]), atol=1e-9)
            # ... on the turn of the paper template beside it
            assert abs(np.mean(curve - data.templates[paper])) <= 180.0
