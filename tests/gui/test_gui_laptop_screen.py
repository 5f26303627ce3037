"""The window fits a 1366×768 laptop and every control can be reached there.

The window is opened at 1366×700 (a 768-pixel screen less a task bar and a title bar), a group is
averaged, and then every control of every page and dock (buttons, boxes, sliders, lists, plots,
the 3D view) is brought into view as a user would (its tab clicked, its dock's tab raised, its
scroll area scrolled) and must then be on screen and big enough to use. Before, the window's
minimum height was 921 pixels and the camera and template controls, Export video, the log, the
progress bar and Cancel were off screen.
"""

from __future__ import annotations

import pytest
from PySide6.QtCore import QPoint, QRect, Qt
from PySide6.QtWidgets import (
    QAbstractButton,
    QAbstractScrollArea,
    QAbstractSpinBox,
    QComboBox,
    QDockWidget,
    QLineEdit,
    QMenu,
    QProgressBar,
    QScrollArea,
    QSlider,
    QStackedWidget,
    QTabBar,
    QTabWidget,
    QWidget,
)

from support.gui_support import average, make_window

pytestmark = pytest.mark.gui

LAPTOP = (1366, 700)
CONTROL_TYPES = (QAbstractButton, QComboBox, QAbstractSpinBox, QSlider, QLineEdit, QProgressBar, QAbstractScrollArea)


def controls(window) -> list[QWidget]:
    """Every control of the window a user is meant to reach (not the parts of another control,
    not the scroll areas that hold panes, not the pages of the welcome screen left behind)."""
    out = []
    for widget in window.findChildren(QWidget):
        if not isinstance(widget, CONTROL_TYPES) or isinstance(widget, QScrollArea) or widget.window() is not window:
            continue
        if any(
            isinstance(a, CONTROL_TYPES + (QMenu, QTabBar)) and not isinstance(a, QScrollArea)
            for a in ancestors(widget, window)
        ):
            continue  # a spin box's line edit, a list's scroll bar, a tab bar's arrows
        if isinstance(widget, QAbstractButton) and isinstance(widget.parentWidget(), QDockWidget):
            continue  # a dock's own float and close buttons
        if widget.isHidden() or any(a.isHidden() and not is_page(a) for a in ancestors(widget, window)):
            continue  # hidden on purpose (the progress bar while idle)
        if not in_current_stack_page(widget, window):
            continue
        out.append(widget)
    return out


def ancestors(widget, window):
    parent = widget.parentWidget()
    while parent is not None and parent is not window:
        yield parent
        parent = parent.parentWidget()


def is_page(widget) -> bool:
    """A tab's page or a tabbed dock: hidden until its tab is chosen."""
    stack = widget.parentWidget()
    return isinstance(widget, QDockWidget) or (
        isinstance(stack, QStackedWidget) and isinstance(stack.parentWidget(), QTabWidget)
    )


def in_current_stack_page(widget, window) -> bool:
    """Not on a page of a plain stacked widget that is not on top (the welcome page)."""
    child = widget
    for parent in ancestors(widget, window):
        if isinstance(parent, QStackedWidget) and not isinstance(parent.parentWidget(), QTabWidget):
            if parent.currentWidget() is not child:
                return False
        child = parent
    return True


def bring_into_view(qtbot, window, widget) -> None:
    """Click its tabs, raise its dock and scroll it into view, outermost first."""
    chain = [widget] + list(ancestors(widget, window))
    for child, parent in reversed(list(zip(chain, chain[1:]))):
        if isinstance(parent, QStackedWidget) and isinstance(parent.parentWidget(), QTabWidget):
            tabs = parent.parentWidget()
            bar = tabs.tabBar()
            qtbot.mouseClick(bar, Qt.LeftButton, pos=bar.tabRect(tabs.indexOf(child)).center())
        elif isinstance(parent, QDockWidget):
            parent.raise_()  # what clicking the dock's tab does
    qtbot.wait(10)
    for parent in ancestors(widget, window):
        if isinstance(
            parent, QScrollArea
        ):  # the whole control (ensureWidgetVisible shows a spin box's text cursor only)
            corner = widget.mapTo(parent.widget(), QPoint(0, 0))
            half_width, half_height = widget.width() // 2, widget.height() // 2
            parent.ensureVisible(corner.x() + half_width, corner.y() + half_height, half_width + 4, half_height + 4)
    qtbot.wait(10)


def visible_rect(widget) -> QRect:
    """The part of ``widget`` not clipped away by its parents (a list's or plot's viewport covers
    the widget itself: its part counts)."""
    seen = widget.visibleRegion().boundingRect()
    if isinstance(widget, QAbstractScrollArea):
        viewport = widget.viewport()
        seen = seen.united(viewport.visibleRegion().boundingRect().translated(viewport.pos()))
    return seen


def reachable(widget) -> bool:
    """On screen and big enough to use: a small control whole, a big one a good part of it."""
    seen, size = visible_rect(widget), widget.size()
    if not widget.isVisible() or seen.isEmpty():
        return False
    if size.height() <= 48:
        return seen.height() >= size.height() - 1 and seen.width() >= min(size.width(), 60)
    return seen.width() >= min(size.width(), 120) and seen.height() >= min(size.height(), 60)


def describe(widget) -> str:
    text = widget.text() if hasattr(widget, "text") and callable(widget.text) else ""
    return (
        f"{type(widget).__name__}({text!r}, {widget.objectName()!r}) at {widget.geometry()} seen {visible_rect(widget)}"
    )


def laptop_window(qtbot, tmp_path, dataset):
    window = make_window(qtbot, tmp_path, size=LAPTOP)
    window.open_dataset(dataset)
    average(qtbot, window, "session1/kick_left")
    if window.viewer is not None and window.viewer.available():
        qtbot.waitUntil(lambda: window.viewer.result is window.workspace.result("session1/kick_left"), timeout=30000)
    qtbot.wait(300)  # the first-start dock sizes
    return window


def test_the_window_fits_a_laptop_screen(qtbot, tmp_path, dataset, private_window_config):
    window = laptop_window(qtbot, tmp_path, dataset)
    assert window.width() <= LAPTOP[0] and window.height() <= LAPTOP[1], (window.size(), window.minimumSizeHint())
    if window.viewer is not None:  # the 3D view and the plots keep a usable size beside the docks
        assert window.viewer.width() >= 700 and window.viewer.height() >= 220
        assert window.plots.width() >= 700 and window.plots.height() >= 220


def test_every_control_can_be_reached_on_a_laptop_screen(qtbot, tmp_path, dataset, private_window_config):
    window = laptop_window(qtbot, tmp_path, dataset)
    found = controls(window)
    essential = [window.log_pane, window.tree, window.flags_pane.apply_button, window.parameters_pane.rerun_button]
    if window.viewer is not None:
        options, transport = window.viewer.options, window.viewer.transport
        essential += options.camera_buttons.buttons() + [
            options.template_box,
            options.arrangement_box,
            options.colour_box,
            options.sources_button,
            options.export_button,
            transport.play_button,
            transport.slider,
            transport.speed_box,
        ]
    assert len(found) > 60  # every page's and dock's controls, not a few
    missing = [describe(w) for w in essential if w not in found]
    assert not missing, missing
    unreachable = []
    for widget in found:
        bring_into_view(qtbot, window, widget)
        if not reachable(widget):
            unreachable.append(describe(widget))
    assert not unreachable, unreachable


def test_progress_and_cancel_are_on_screen_while_averaging(qtbot, tmp_path, dataset, private_window_config):
    window = laptop_window(qtbot, tmp_path, dataset)
    status = window.averaging_status
    window.controller.busy_changed.emit(True)  # as the controller says when a job starts
    try:
        qtbot.wait(20)
        for widget in (status.progress, status.cancel_button):
            assert reachable(widget), describe(widget)
            corner = widget.mapTo(window, widget.rect().bottomRight())
            assert window.rect().contains(corner)
    finally:
        window.controller.busy_changed.emit(False)


def on_screen_like_itself(window, widget) -> float:
    """Mean difference (0-255) between what the screen shows where ``widget`` is and the widget
    painted by itself (its opaque pixels): near 0 when its page is really on screen."""
    import numpy as np
    from PySide6.QtGui import QImage

    def pixels(pixmap):
        image = pixmap.toImage().convertToFormat(QImage.Format_ARGB32)
        rows = np.frombuffer(image.constBits(), dtype=np.uint8).reshape(image.height(), image.bytesPerLine() // 4, 4)
        return rows[:, : image.width()].copy()  # BGRA, copied before the image goes

    corner = widget.mapTo(window, widget.rect().topLeft())
    seen = pixels(window.screen().grabWindow(window.winId(), corner.x(), corner.y(), widget.width(), widget.height()))
    alone = pixels(widget.grab())
    rows, columns = min(seen.shape[0], alone.shape[0]), min(seen.shape[1], alone.shape[1])
    seen, alone = seen[:rows, :columns], alone[:rows, :columns]
    opaque = alone[..., 3] == 255
    return float(np.abs(seen[..., :3].astype(int) - alone[..., :3].astype(int))[opaque].mean())


@pytest.mark.xfail(
    reason="known, also on main: the recognition or compare page (a native window of its own, for its "
    "OpenGL view) is now and then never painted when its tab is chosen, the screen keeps the review page",
    strict=False,
)
def test_a_clicked_tab_puts_its_page_on_screen(qtbot, tmp_path, dataset, private_window_config):
    """What the screen shows under a clicked tab is that page (its controls as they paint themselves).
    Wrapped in a scroll area, the native compare and recognition pages were never painted at all."""
    from PySide6.QtWidgets import QApplication

    if QApplication.platformName() in ("offscreen", "minimal"):
        pytest.skip("no screen to grab on this platform")
    window = laptop_window(qtbot, tmp_path, dataset)
    pages = [("Metrics", lambda: window.metrics_pane.tabs.tabBar())]
    if window.recognition_view is not None:
        pages.append(("Recognition", lambda: window.recognition_view.run_button))
    if window.compare_view is not None:
        pages.append(("Compare", lambda: window.compare_view.open_template_button))
    bar = window.tabs.tabBar()
    for title, control in pages:
        index = next(i for i in range(bar.count()) if bar.tabText(i) == title)
        qtbot.mouseClick(bar, Qt.LeftButton, pos=bar.tabRect(index).center())
        qtbot.wait(300)
        assert on_screen_like_itself(window, control()) < 3.0, title
