"""Helpers shared by the GUI tests: a window with private settings, waiting for the worker."""

from __future__ import annotations

import pytest

from support.paths import has_display


@pytest.fixture
def private_window_config(tmp_path, monkeypatch):
    """A display, and a config folder of the test's own (recent datasets, read-only sessions)."""
    require_display()
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


@pytest.fixture
def dataset(tmp_path):
    """Three small synthetic groups (``review_datasets.write_small_dataset``)."""
    from support.review_datasets import write_small_dataset

    return write_small_dataset(tmp_path / "ds")


def require_display() -> None:
    if not has_display():
        pytest.skip("no display: run under xvfb-run (or QT_QPA_PLATFORM=offscreen)")


def make_window(qtbot, tmp_path, *, auto_average: bool = False, name: str = "settings.ini", views=None, size=None):
    from PySide6.QtCore import QSettings

    from mocap_studio.gui.main_window import MainWindow

    settings = QSettings(str(tmp_path / name), QSettings.IniFormat)
    import os

    if views is None:
        views = tuple(
            v for v in os.environ.get("MOCAP_TEST_VIEWS", "viewer3d,recognition_view,compare_view").split(",") if v
        )
    window = MainWindow(settings=settings, auto_average=auto_average, optional_views=views)
    window.quiet = True  # messages go to the log and last_message, not to a dialog nobody closes
    qtbot.addWidget(window, before_close_func=lambda w: None)
    if size is not None:
        window.resize(*size)  # the first window's size (it fills the screen it opens on)
    window.show()
    window.activateWindow()  # keyboard shortcuts need the active window (Xvfb has no window manager)
    qtbot.waitExposed(window)
    return window


def wait_idle(qtbot, window, timeout_ms: int = 60000) -> None:
    qtbot.waitUntil(lambda: not window.controller.busy, timeout=timeout_ms)


def average(qtbot, window, group: str, timeout_ms: int = 60000):
    window.view.select_group(group)
    window.average_current()
    wait_idle(qtbot, window, timeout_ms)
    result = window.workspace.result(group)
    assert result is not None, window.workspace.group_error(group)
    return result


def open_privately(window, dataset, tmp_path) -> None:
    """Open a shared dataset (the session-wide demo) with the session file kept in tmp_path, so
    one test's review never reaches another test through the dataset folder."""
    workspace = window.workspace
    workspace.autosave = False
    window.open_dataset(dataset)
    workspace.session.path = tmp_path / "session.json"
    workspace.autosave = True
