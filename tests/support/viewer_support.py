"""Shared by the 3D viewer tests: a viewer on a small synthetic group, the marks that need OpenGL."""

from __future__ import annotations

import os

import pytest

from support.review_synthetic import synthetic_result

needs_gl = pytest.mark.skipif(
    not os.environ.get("DISPLAY") or os.environ.get("QT_QPA_PLATFORM") == "offscreen",
    reason="3D needs an X display with OpenGL (run under xvfb-run)",
)
NOISY = "LeftForearm"


@pytest.fixture(scope="module")
def result():
    return synthetic_result(count=4, frames=40, noisy_joint=NOISY, seed=5)


@pytest.fixture(scope="module")
def other_result():
    return synthetic_result(count=3, frames=25, noisy_joint=None, seed=9)


@pytest.fixture
def viewer(qtbot, result):
    from mocap_studio.gui.viewer3d import SkeletonViewer

    widget = SkeletonViewer()
    qtbot.addWidget(widget)
    widget.resize(800, 600)
    widget.show()
    qtbot.waitExposed(widget)
    if not widget.available():
        pytest.skip(f"3D unavailable here: {widget.unavailable_reason}")
    widget.set_result(result)
    return widget
