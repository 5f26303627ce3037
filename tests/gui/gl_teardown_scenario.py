"""Run by test_gui_gl_teardown.py in a child pytest (not collected itself): two tests in a row,
each with a window holding a Compare view, as the GUI tests have them."""

from __future__ import annotations

import pytest


@pytest.fixture
def window(qtbot):
    from PySide6.QtWidgets import QLabel, QVBoxLayout, QWidget

    from mocap_studio.gui.compare_view import CompareView

    holder = QWidget()
    layout = QVBoxLayout(holder)
    holder.label = QLabel("short")
    holder.label.setWordWrap(True)
    holder.view = CompareView()
    layout.addWidget(holder.label)
    layout.addWidget(holder.view, 1)
    qtbot.addWidget(holder)  # closed and deleted later, when the next test's events run
    holder.resize(1200, 900)
    holder.show()
    yield holder
    holder.view.shutdown()  # what an owner does before it goes (the main window on close)


@pytest.mark.parametrize("round", range(3))
def test_a_window_whose_3d_view_is_resized(qtbot, window, round):
    qtbot.wait(200)
    window.label.setText("a long line that wraps and makes the 3D view smaller " * (20 + 10 * round))
    qtbot.wait(500)
