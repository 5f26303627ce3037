"""The window draws the rotation-space templates' Euler channels in the channel plots."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.review.plot_data import channel_plot_data

pytestmark = pytest.mark.gui


def test_the_window_draws_them(qtbot, tmp_path):
    from support.gui_support import average, make_window, require_display
    from support.review_synthetic import synthetic_recordings, write_group

    require_display()
    write_group(tmp_path / "ds" / "swing", synthetic_recordings(4, 30, seed=2))
    window = make_window(qtbot, tmp_path)
    window.open_dataset(tmp_path / "ds")
    result = average(qtbot, window, "swing")
    if not getattr(result, "rotation_motion", None):
        pytest.skip("this result computed no rotation-space template")
    window.view.select_channel("LeftForearm.Rz")
    for method in ("la-rot", "na-rot"):
        item = window.plots.template_items[method]
        x, y = item.getData()
        assert y is not None and len(y) == result.frames and item.isVisible()
        np.testing.assert_allclose(y, channel_plot_data(result, "LeftForearm.Rz").templates[method])
